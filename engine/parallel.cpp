#include "engine/parallel.hpp"

#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace av {

namespace {

thread_local BlockTeam* tl_team = nullptr;
thread_local bool tl_alone = false; // inside a ThreadScope of one thread

constexpr unsigned front_shift = 20, epoch_shift = 40;
constexpr std::uint64_t field = BlockTeam::max_blocks;
// The epoch is the word's top 24 bits: it wraps after 2^24 loops, long after any take of an
// earlier loop could still be pending (a loop ends only when every block of it is done).
constexpr std::uint64_t epoch_mask = (std::uint64_t{1} << (64 - epoch_shift)) - 1;

std::uint64_t pack(std::uint64_t epoch, std::uint64_t front, std::uint64_t back) {
  return ((epoch & epoch_mask) << epoch_shift) | (front << front_shift) | back;
}

void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

/// Restores this thread's team when a loop ends, however it ends.
struct TeamGuard {
  BlockTeam* saved = tl_team;
  TeamGuard() { tl_team = nullptr; } // a loop inside a block runs on TBB, not on this team
  ~TeamGuard() { tl_team = saved; }
};

} // namespace

BlockTeam* current_team() {
  return tl_team;
}

bool scope_alone() {
  return tl_alone;
}

BlockTeam::BlockTeam(int threads) : shares_(static_cast<std::size_t>(std::max(1, threads))) {
  for (int k = 1; k < threads; ++k)
    helpers_.emplace_back([this, k] { helper(k); });
}

BlockTeam::~BlockTeam() {
  stop_.store(true);
  epoch_.fetch_add(1); // changes the word the helpers wait on
  {
    const std::lock_guard<std::mutex> lock(sleep_mutex_);
    wake_.notify_all();
  }
  for (std::thread& t : helpers_)
    t.join();
}

bool BlockTeam::take(int share, std::uint64_t epoch, bool front, std::size_t& block) {
  std::atomic<std::uint64_t>& word = shares_[static_cast<std::size_t>(share)].word;
  std::uint64_t w = word.load(std::memory_order_acquire);
  for (;;) {
    const std::uint64_t f = (w >> front_shift) & field, b = w & field;
    if ((w >> epoch_shift) != (epoch & epoch_mask) || f >= b)
      return false;
    const std::uint64_t taken = front ? pack(epoch, f + 1, b) : pack(epoch, f, b - 1);
    if (word.compare_exchange_weak(w, taken, std::memory_order_acq_rel,
                                   std::memory_order_acquire)) {
      block = static_cast<std::size_t>(front ? f : b - 1);
      return true;
    }
  }
}

void BlockTeam::work(int who, std::uint64_t epoch) {
  const int n = threads();
  std::size_t block = 0, did = 0;
  for (int k = 0; k < n; ++k) { // its own share from the front, then the others' from the back
    const int share = (who + k) % n;
    while (take(share, epoch, k == 0, block)) {
      // A taken block keeps its loop from ending (it is counted done only below, after it ran),
      // so body_ and ctx_ are that loop's.
      if (!failed_.load(std::memory_order_relaxed)) {
        try {
          body_(ctx_, block);
        } catch (...) {
          if (!failed_.exchange(true))
            error_ = std::current_exception();
        }
      }
      ++did;
    }
  }
  // One add per thread and loop, not one per block: done_ is the one line both threads write,
  // and an add per block moved it between the cores some eight times a loop each.
  if (did)
    done_.fetch_add(did, std::memory_order_release);
}

void BlockTeam::helper(int who) {
  using Clock = std::chrono::steady_clock;
  std::uint64_t seen = 0; // the epoch the team was made with: a loop or the end may come first
  for (;;) {
    auto idle_since = Clock::now();
    unsigned spins = 0;
    std::uint64_t e;
    while ((e = epoch_.load(std::memory_order_acquire)) == seen && !stop_.load()) {
      cpu_relax();
      if (++spins % 256 == 0 &&
          std::chrono::duration<double>(Clock::now() - idle_since).count() > spin_seconds) {
        // (A mutex and a condition variable rather than atomic::wait, whose libstdc++ 12
        // implementation for 8-byte words lost this wake-up at the team's end.)
        std::unique_lock<std::mutex> lock(sleep_mutex_);
        sleepers_.fetch_add(1);
        wake_.wait(lock, [&] { return epoch_.load() != seen || stop_.load(); });
        sleepers_.fetch_sub(1);
        idle_since = Clock::now();
      }
    }
    if (stop_.load())
      return;
    work(who, e);
    seen = e;
  }
}

void BlockTeam::run(std::size_t blocks, void (*body)(const void*, std::size_t), const void* ctx) {
  body_ = body;
  ctx_ = ctx;
  failed_.store(false, std::memory_order_relaxed);
  error_ = nullptr;
  done_.store(0, std::memory_order_relaxed);
  const std::uint64_t epoch = epoch_.load(std::memory_order_relaxed) + 1;
  const std::size_t n = shares_.size();
  for (std::size_t k = 0; k < n; ++k)
    shares_[k].word.store(pack(epoch, blocks * k / n, blocks * (k + 1) / n),
                          std::memory_order_relaxed);
  epoch_.store(epoch); // publishes the shares and body_
  // A helper counts itself asleep before it tests the epoch, so either it sees this store or
  // this load sees it and wakes it (both sequentially consistent).
  if (sleepers_.load() > 0) {
    const std::lock_guard<std::mutex> lock(sleep_mutex_);
    wake_.notify_all();
  }
  {
    TeamGuard guard;
    work(0, epoch);
    while (done_.load(std::memory_order_acquire) < blocks)
      cpu_relax();
  }
  if (error_)
    std::rethrow_exception(error_);
}

ThreadScope::ThreadScope(int threads)
    : limit_(tbb::global_control::max_allowed_parallelism,
             static_cast<std::size_t>(std::max(1, threads))),
      previous_(tl_team), previous_alone_(tl_alone) {
  tl_alone = threads <= 1;
  if (threads <= 1)
    tl_team = nullptr;
  else if (!previous_ || previous_->threads() > threads) {
    team_ = std::make_unique<BlockTeam>(threads);
    tl_team = team_.get();
  }
}

ThreadScope::~ThreadScope() {
  tl_team = previous_;
  tl_alone = previous_alone_;
}

} // namespace av
