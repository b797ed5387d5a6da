#include "systems/packing.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "engine/parallel.hpp"
#include "systems/contact_pipeline.hpp"
#include "systems/force_accumulate.hpp"
#include "systems/integrate.hpp"
#include "systems/neighbor_rebuild.hpp"

namespace av::sys {
namespace {

double max_overlap_ratio(const World& w) {
  const ContactStore& c = w.contacts;
  const ParticleStore& p = w.particles;
  return deterministic_reduce<MaxValue>(
             c.size(),
             [&](std::size_t b, std::size_t e) {
               MaxValue r;
               for (std::size_t k = b; k < e; ++k)
                 if (c.overlap[k] > 0)
                   r.v = std::max(r.v, c.overlap[k] /
                                           (2.0 * std::min(p.radius[c.i[k]], p.radius[c.j[k]])));
               return r;
             })
      .v;
}

} // namespace

void random_start(const SceneConfig& scene, const Derived& d, double scale, World& w) {
  const std::size_t n = static_cast<std::size_t>(scene.particles.n);
  ParticleStore& p = w.particles;
  p.resize(n);
  std::mt19937_64 rng(static_cast<std::uint64_t>(scene.particles.seed));
  // 50:50 mixture in random order.
  std::vector<std::uint8_t> species(n);
  for (std::size_t k = 0; k < n; ++k)
    species[k] = k < (n + 1) / 2 ? 0 : 1;
  std::shuffle(species.begin(), species.end(), rng);
  const double L = d.box_length;
  w.box = Box{};
  w.box.length = L;
  std::uniform_real_distribution<double> u(-0.5 * L, 0.5 * L);

  // Grid for overlap checks during random sequential addition.
  const double cell = scale * d.d_large;
  const int nc = std::max(1, static_cast<int>(std::floor(L / cell)));
  const double cw = L / nc;
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nc) * nc);
  auto cidx = [&](double v) { return std::clamp(static_cast<int>((v + 0.5 * L) / cw), 0, nc - 1); };
  for (std::size_t k = 0; k < n; ++k) {
    const double diam = species[k] ? d.d_large : d.d_small;
    const double r = 0.5 * scale * diam;
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const double x = u(rng), y = u(rng);
      const int cx = cidx(x), cy = cidx(y);
      bool ok = true;
      const int reach = nc >= 3 ? 1 : nc; // whole grid when it is tiny
      for (int a = -reach; a <= reach && ok; ++a)
        for (int b = -reach; b <= reach && ok; ++b) {
          const auto& bucket = grid[static_cast<std::size_t>(((cy + a) % nc + nc) % nc) * nc +
                                    static_cast<std::size_t>(((cx + b) % nc + nc) % nc)];
          for (std::uint32_t q : bucket) {
            double dx = x - p.x[q], dy = y - p.y[q];
            w.box.minimum_image(dx, dy);
            const double s = r + p.radius[q];
            if (dx * dx + dy * dy < s * s) {
              ok = false;
              break;
            }
          }
        }
      if (ok) {
        p.x[k] = x;
        p.y[k] = y;
        p.radius[k] = r;
        grid[static_cast<std::size_t>(cy) * nc + static_cast<std::size_t>(cx)].push_back(
            static_cast<std::uint32_t>(k));
        placed = true;
      }
    }
    if (!placed)
      throw std::runtime_error("packing: could not place particle " + std::to_string(k) +
                               " at packing.phi_start; lower it");
  }
  for (std::size_t k = 0; k < n; ++k) {
    const double diam = species[k] ? d.d_large : d.d_small;
    p.species[k] = species[k];
    p.tag[k] = static_cast<std::uint32_t>(k);
    p.inv_mass[k] = 1.0;                    // m = 1 for every disk
    p.inv_inertia[k] = 8.0 / (diam * diam); // I = m d^2 / 8
    p.vx[k] = p.vy[k] = p.omega[k] = 0.0;
    p.fx[k] = p.fy[k] = p.torque[k] = 0.0;
  }
}

PackingReport make_packing(const SceneConfig& scene, const Derived& d, World& w) {
  PackingReport rep;
  const double s0 = std::sqrt(scene.packing.phi_start / scene.particles.phi);
  random_start(scene, d, s0, w);
  w.dt = scene.packing.dt;
  w.strain_step = 0.0;
  w.contacts = ContactStore{};
  ParticleStore& p = w.particles;
  std::vector<double> final_radius(p.size());
  for (std::size_t k = 0; k < p.size(); ++k)
    final_radius[k] = 0.5 * (p.species[k] ? d.d_large : d.d_small);

  // The scene's normal law and constants, frictionless, with the attractive force clamped.
  const ContactSteps contacts = contact_steps(packing_model(scene), false);
  const ForceAccumulateParams fa{.frictional = false};
  const IntegrateParams ip{.rotation = false};
  auto step = [&] {
    integrate_first_half(ip, w);
    neighbor_update(w);
    run_contact_steps(contacts, w);
    force_accumulate(fa, w);
    integrate_second_half(ip, w);
    viscous_damping(scene.packing.damping, w);
    ++rep.steps;
  };

  const std::int64_t stages = std::min<std::int64_t>(scene.packing.grow_steps, 200);
  const std::int64_t per_stage = std::max<std::int64_t>(1, scene.packing.grow_steps / stages);
  for (std::int64_t s = 1; s <= stages; ++s) {
    const double scale = s0 + (1.0 - s0) * static_cast<double>(s) / static_cast<double>(stages);
    for (std::size_t k = 0; k < p.size(); ++k)
      p.radius[k] = scale * final_radius[k];
    neighbor_configure(w, scene.neighbor.skin);
    for (std::int64_t q = 0; q < per_stage; ++q)
      step();
    rep.max_overlap_ratio = std::max(rep.max_overlap_ratio, max_overlap_ratio(w));
  }
  // Damped relaxation at the final size, until the kinetic energy per disk is negligible.
  const double ke_tol = 1e-14 * static_cast<double>(p.size());
  for (std::int64_t q = 0; q < scene.packing.relax_steps; ++q) {
    step();
    if (q % 100 == 99) {
      double ke = 0;
      for (std::size_t k = 0; k < p.size(); ++k)
        ke += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
      if (ke < ke_tol)
        break;
    }
  }
  rep.max_overlap_ratio = std::max(rep.max_overlap_ratio, max_overlap_ratio(w));
  rep.final_overlap_ratio = max_overlap_ratio(w);
  for (std::size_t k = 0; k < p.size(); ++k) {
    rep.kinetic_energy += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
    p.vx[k] = p.vy[k] = p.omega[k] = 0.0;
  }
  std::fill(w.contacts.xi_t.begin(), w.contacts.xi_t.end(), 0.0);
  w.box.strain = w.box.time = 0.0;
  w.box.step = 0;
  assign_masses(scene, w);
  return rep;
}

void assign_masses(const SceneConfig& scene, World& w) {
  ParticleStore& p = w.particles;
  const bool area = scene.particles.mass == "area";
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double diam = 2.0 * p.radius[k];
    // m = (d/d0)^2 with d0 = 1 (a disk of the mean diameter has m = 1), or m = 1.
    const double m = area ? diam * diam : 1.0;
    p.inv_mass[k] = 1.0 / m;
    p.inv_inertia[k] = 8.0 / (m * diam * diam); // I = m d^2 / 8
  }
}

} // namespace av::sys
