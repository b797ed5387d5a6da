#include "systems/contact_force.hpp"

#include "engine/parallel.hpp"
#include "kernels/contact_law.hpp"
#include "kernels/dispatch.hpp"

namespace av::sys {

kern::ParticleColumns particle_columns(const ParticleStore& p, bool spins) {
  kern::ParticleColumns pc;
  pc.x = p.x.data();
  pc.y = p.y.data();
  pc.vx = p.vx.data();
  pc.vy = p.vy.data();
  pc.fx = p.fx.data();
  pc.fy = p.fy.data();
  pc.inv_mass = p.inv_mass.data();
  pc.radius = p.radius.data();
  if (spins) {
    pc.omega = p.omega.data();
    pc.torque = p.torque.data();
    pc.inv_inertia = p.inv_inertia.data();
  }
  return pc;
}

void slot_geometry(const World& w, Column<double>& nx, Column<double>& ny, Column<double>& dist) {
  const ParticleStore& p = w.particles;
  const ContactStore& c = w.contacts;
  for (Column<double>* col : {&nx, &ny, &dist})
    resize_column(*col, c.size());
  parallel_blocks(c.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const std::uint32_t i = c.i[k], j = c.j[k];
      const auto [dx, dy] = slot_separation(w, k);
      // the geometry does not depend on the velocities: zeros
      const auto g = kern::pair_geometry(dx, dy, p.radius[i], p.radius[j], 0.0, 0.0, 0.0, 0.0, 0.0);
      nx[k] = g.nx;
      ny[k] = g.ny;
      dist[k] = g.dist;
    }
  });
}

void store_geometry(World& w) {
  ContactStore& c = w.contacts;
  if (!geometry_stored(c))
    slot_geometry(w, c.nx, c.ny, c.dist);
}

void contact_force(const ContactForceParams& prm, World& w) {
  ParticleStore& p = w.particles;
  ContactStore& c = w.contacts;
  using kern::TangentialMode;
  const bool frictional = prm.tangential != TangentialMode::none;
  release(c.vn);
  if (prm.tangential == TangentialMode::history ||
      prm.tangential == TangentialMode::history_peculiar)
    c.vt.resize(c.size());
  else
    release(c.vt);

  if (!prm.records_filled || c.records.size() != p.size() * kern::record::stride) {
    const kern::ParticleColumns pc = particle_columns(p, frictional);
    c.records.resize(p.size() * kern::record::stride);
    double* fill = c.records.data();
    const double h = 0.5 * w.dt;
    parallel_blocks(p.size(),
                    [&](std::size_t b, std::size_t e) { kern::fill_records(fill, pc, h, b, e); });
  }
  const double* rec = c.records.data();

  kern::ContactColumns cols;
  cols.i = c.i.data();
  cols.j = c.j.data();
  cols.image_x = c.image_x.data();
  cols.image_y = c.image_y.data();
  cols.particles = rec;
  if (frictional)
    cols.xi_t = c.xi_t.data();
  cols.overlap = c.overlap.data();
  cols.fn = c.fn.data();
  cols.vt = c.vt.data();
  cols.ft = c.ft.data();
  cols.sliding = c.sliding.data();
  if (prm.pair_forces &&
      (prm.tangential == TangentialMode::none || prm.tangential == TangentialMode::capped)) {
    resize_column(c.pair_force, kern::pair_force_stride * c.size());
    cols.pair_force = c.pair_force.data();
  } else {
    release(c.pair_force);
  }
  // With the forces final and in pair_force, no system of the step reads nx, ny and dist (the
  // gather reads the records, the stress sums are the pass's): they are not stored.
  if (cols.pair_force) {
    release(c.nx);
    release(c.ny);
    release(c.dist);
  } else {
    for (Column<double>* col : {&c.nx, &c.ny, &c.dist})
      resize_column(*col, c.size());
    cols.nx = c.nx.data();
    cols.ny = c.ny.data();
    cols.dist = c.dist.data();
  }

  kern::ContactConstants k;
  k.offset = w.box.offset;
  k.length = w.box.length;
  k.shear_rate = w.box.shear_rate;
  k.dt = w.dt;
  k.k_n = prm.k_n;
  k.eta_n = prm.eta_n;
  k.clamp = prm.clamp_attractive ? 1.0 : 0.0;
  k.k_t = prm.k_t;
  k.eta_t = prm.eta_t;
  k.mu = prm.mu;
  k.advance_history = prm.advance_history;
  k.tangential = prm.tangential;
  k.normal = prm.normal;
  k.tangential_stiffness = prm.tangential_stiffness;
  const bool sums = prm.stress && (prm.tangential == TangentialMode::none ||
                                   prm.tangential == TangentialMode::capped);
  if (sums) {
    prm.stress->blocks.resize(block_count(c.size()));
    prm.stress->rebuilds = w.neighbor.rebuilds;
    prm.stress->slots = c.size();
  }
  parallel_blocks(c.size(), [&](std::size_t b, std::size_t e) {
    if (!sums)
      return kern::run_contact_pass(cols, k, b, e);
    kern::ContactColumns block = cols;
    block.stress = &prm.stress->blocks[b / block_size];
    *block.stress = kern::StressLanes{};
    kern::run_contact_pass(block, k, b, e);
  });
}

} // namespace av::sys
