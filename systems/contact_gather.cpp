#include "systems/contact_gather.hpp"

#include <atomic>
#include <memory>
#include <stdexcept>
#include <vector>

#include "engine/parallel.hpp"
#include "systems/stress.hpp"

namespace av::sys {
namespace {

// Every sweep's number, unique in the process: a block's flag holds the number of the sweep
// that finished it, so the flags need no clearing and a thread's memo (below) cannot mistake
// another sweep's blocks for this one's.
std::atomic<std::uint64_t> next_sweep{1};

// The calling thread's scratch, kept between steps (no allocation in the steady state).
struct SweepState {
  std::unique_ptr<std::atomic<std::uint64_t>[]> done; // per block: the sweep that finished it
  std::size_t capacity = 0;
  std::vector<std::vector<std::uint32_t>> deferred; // per block: its particles left for later
  std::size_t last_deferred = 0;
};
thread_local SweepState calling;

// An executing thread's memo: after block `block` of sweep `sweep`, blocks [ready, block] were
// done. Its next block, if it is block + 1, starts from there instead of scanning every flag
// below it again (one thread taking the blocks in order scans each flag once a sweep).
struct Memo {
  std::uint64_t sweep = 0;
  std::size_t block = 0, ready = 0;
};
thread_local Memo memo;

// The lowest block m such that blocks [m, blk) are all done: the particles of blk whose slots
// all lie in blocks >= m can be gathered now.
std::size_t ready_from(const std::atomic<std::uint64_t>* done, std::uint64_t sweep,
                       std::size_t blk) {
  std::size_t m = (memo.sweep == sweep && memo.block + 1 == blk) ? memo.ready : blk;
  while (m > 0 && done[m - 1].load(std::memory_order_acquire) == sweep)
    --m;
  memo = Memo{sweep, blk, m};
  return m;
}

} // namespace

std::size_t contact_gather_deferred() {
  return calling.last_deferred;
}

namespace {

// The sweep, its blocks run by `run_blocks(n, body)` (parallel_blocks, or the tests' order).
template <class RunBlocks>
void sweep(const ContactGatherParams& prm, World& w, RunBlocks&& run_blocks) {
  using kern::TangentialMode;
  const TangentialMode mode = prm.force.tangential;
  if (!prm.force.pair_forces || !prm.gather.pair_forces ||
      !(mode == TangentialMode::none || mode == TangentialMode::capped))
    throw std::invalid_argument("contact_gather: needs the pass's final forces as pair_force "
                                "records (modes none and capped, pair_forces set on both)");
  ParticleStore& p = w.particles;
  const ContactStore& c = w.contacts;
  const std::size_t n = p.size();
  if (c.slot_first.size() != n + 1 || c.incident_first.size() != n + 1) {
    contact_force(prm.force, w); // no pair list yet: the two systems, as they handle it
    force_accumulate(prm.gather, w);
    return;
  }
  const ContactPass pass = prepare_contact_pass(prm.force, w);
  const std::size_t blocks = block_count(n);
  if (pass.stress) {
    pass.stress->blocks.resize(blocks);
    pass.stress->particles = n;
  }
  KineticPartials* ke = prm.gather.kick ? prm.gather.kinetic : nullptr;
  if (ke)
    ke->blocks.resize(blocks);

  SweepState& st = calling;
  if (st.capacity < blocks) {
    st.done = std::make_unique<std::atomic<std::uint64_t>[]>(blocks); // zero: no sweep's
    st.capacity = blocks;
  }
  if (st.deferred.size() < blocks)
    st.deferred.resize(blocks);
  const std::uint64_t sweep = next_sweep.fetch_add(1);
  std::atomic<std::uint64_t>* done = st.done.get();
  std::vector<std::uint32_t>* deferred = st.deferred.data();

  const std::uint32_t* own = c.slot_first.data();
  const std::uint32_t* jfirst = c.incident_first.data();
  const std::uint32_t* inc = c.incident.data();
  const std::uint32_t* first_of = c.i.data();
  const double h = 0.5 * w.dt;
  const bool spins = prm.gather.frictional;

  run_blocks(n, [&](std::size_t b, std::size_t e) {
    const std::size_t blk = b / block_size;
    run_contact_range(pass, pass.stress ? &pass.stress->blocks[blk] : nullptr, own[b], own[e]);
    done[blk].store(sweep, std::memory_order_release); // this block's records are written
    std::vector<std::uint32_t>& later = deferred[blk];
    later.clear();
    const std::size_t m = ready_from(done, sweep, blk);
    if (m == 0) {
      gather_record_range(prm.gather, c, p, h, b, e);
    } else {
      // Particle q's earliest slot is its first incident one (the incidence keeps slot order,
      // which is i order): q is ready if that slot's i lies in a block >= m.
      std::size_t run = b;
      for (std::size_t q = b; q < e; ++q) {
        const std::uint32_t s = jfirst[q];
        if (s < jfirst[q + 1] && first_of[inc[s]] / block_size < m) {
          if (run < q)
            gather_record_range(prm.gather, c, p, h, run, q);
          later.push_back(static_cast<std::uint32_t>(q));
          run = q + 1;
        }
      }
      if (run < e)
        gather_record_range(prm.gather, c, p, h, run, e);
    }
    if (ke && later.empty()) // the block's final velocities, still in cache
      kinetic_block(w, spins, ke->blocks, b, e);
  });

  // After the sweep every record is written: the particles left over, then their blocks'
  // kinetic lanes (each particle's sums are its own, so when it is gathered changes nothing).
  st.last_deferred = 0;
  for (std::size_t blk = 0; blk < blocks; ++blk) {
    std::vector<std::uint32_t>& later = deferred[blk];
    if (later.empty())
      continue;
    st.last_deferred += later.size();
    for (const std::uint32_t q : later)
      gather_record_range(prm.gather, c, p, h, q, q + 1);
    if (ke)
      kinetic_block(w, spins, ke->blocks, blk * block_size, std::min(n, (blk + 1) * block_size));
    later.clear();
  }
  if (ke)
    ke->fresh = true;
}

} // namespace

void contact_gather(const ContactGatherParams& prm, World& w) {
  sweep(prm, w, [](std::size_t n, auto&& body) { parallel_blocks(n, body); });
}

void contact_gather_in_order(const ContactGatherParams& prm, World& w,
                             const std::vector<std::size_t>& order) {
  sweep(prm, w, [&order](std::size_t n, auto&& body) {
    std::vector<bool> seen(block_count(n), false);
    if (order.size() != seen.size())
      throw std::invalid_argument("contact_gather_in_order: the order must name every block");
    for (const std::size_t blk : order) {
      if (blk >= seen.size() || seen[blk])
        throw std::invalid_argument("contact_gather_in_order: not a permutation of the blocks");
      seen[blk] = true;
      call_block(body, n, blk);
    }
  });
}

} // namespace av::sys
