#include "systems/stress.hpp"

#include <vector>

#include "engine/parallel.hpp"
#include "kernels/dispatch.hpp"
#include "systems/contact_force.hpp"

namespace av::sys {
namespace {

// The partials describe the current pair list: the same rebuild and slot count.
bool current(const StressPartials* s, const World& w) {
  const std::size_t n = w.contacts.size();
  return s && s->rebuilds == w.neighbor.rebuilds && s->slots == n &&
         s->blocks.size() == block_count(n);
}

} // namespace

void kinetic_block(const World& w, bool spins, std::vector<kern::KineticLanes>& blocks,
                   std::size_t b, std::size_t e) {
  const ParticleStore& p = w.particles;
  kern::KineticColumns kc;
  kc.vx = p.vx.data();
  kc.vy = p.vy.data();
  kc.inv_mass = p.inv_mass.data();
  if (spins) {
    kc.omega = p.omega.data();
    kc.inv_inertia = p.inv_inertia.data();
  }
  kern::KineticLanes& lanes = blocks[b / block_size];
  lanes = kern::KineticLanes{};
  kc.lanes = lanes.lane;
  kern::run_kinetic_pass(kc, b, e);
}

void stress(const StressParams& prm, World& w) {
  const ContactStore& c = w.contacts;
  const ParticleStore& p = w.particles;
  const std::vector<kern::StressLanes>* blocks = nullptr;
  // The caller's scratch: a name bound here, since inside the parallel lambda a thread_local's
  // name would denote each worker's own copy.
  thread_local StressPartials own_scratch;
  StressPartials& own = own_scratch;
  if (current(prm.partials, w)) {
    blocks = &prm.partials->blocks;
  } else {
    kern::StressColumns cols;
    thread_local Column<double> nx, ny, dist; // when the pass did not store them
    const bool stored = geometry_stored(c);
    if (!stored)
      slot_geometry(w, nx, ny, dist);
    cols.nx = stored ? c.nx.data() : nx.data();
    cols.ny = stored ? c.ny.data() : ny.data();
    cols.dist = stored ? c.dist.data() : dist.data();
    cols.fn = c.fn.data();
    cols.overlap = c.overlap.data();
    if (prm.frictional) {
      cols.ft = c.ft.data();
      cols.sliding = c.sliding.data();
    }
    own.blocks.resize(block_count(c.size()));
    parallel_blocks(c.size(), [&](std::size_t b, std::size_t e) {
      kern::StressColumns block = cols;
      block.sums = &own.blocks[b / block_size];
      *block.sums = kern::StressLanes{};
      kern::run_stress_pass(block, b, e);
    });
    blocks = &own.blocks;
  }
  using S = kern::StressLanes;
  double sum[S::count] = {};
  for (const S& b : *blocks)
    for (std::size_t q = 0; q < S::count; ++q)
      sum[q] += b.total(q);

  const double a = -1.0 / (w.box.length * w.box.length);
  Observables& o = w.obs;
  o.sxx = a * sum[S::sxx];
  o.sxy = a * sum[S::sxy];
  o.syx = a * sum[S::syx];
  o.syy = a * sum[S::syy];
  o.sigma = 0.5 * (o.sxy + o.syx);
  o.sigma_n = a * sum[S::sn];
  o.sigma_t = prm.frictional ? a * sum[S::st] : 0.0;
  o.pressure = -0.5 * (o.sxx + o.syy);
  o.contacts = static_cast<std::int64_t>(sum[S::contacts]);
  o.sliding = static_cast<std::int64_t>(sum[S::sliding]);
  // Particle q in lane q % 8 of its block, lanes and blocks added in order: the same bits for
  // any instruction set and thread count, and whether the gather left them or not.
  const std::size_t nblocks = block_count(p.size());
  const std::vector<kern::KineticLanes>* energy = nullptr;
  thread_local std::vector<kern::KineticLanes> energy_scratch;
  if (prm.kinetic && prm.kinetic->fresh && prm.kinetic->blocks.size() == nblocks) {
    energy = &prm.kinetic->blocks;
  } else {
    std::vector<kern::KineticLanes>& own_energy = energy_scratch;
    own_energy.resize(nblocks);
    parallel_blocks(p.size(), [&](std::size_t b, std::size_t e) {
      kinetic_block(w, prm.frictional, own_energy, b, e);
    });
    energy = &own_energy;
  }
  if (prm.kinetic)
    prm.kinetic->fresh = false;
  double kinetic = 0.0;
  for (const kern::KineticLanes& b : *energy)
    kinetic += b.total();
  o.kinetic_energy = kinetic;
  o.at_step = w.box.step;
}

} // namespace av::sys
