// Checks that Mlp::Forward/Backward and Adam::Step never allocate, by
// interposing malloc in this test executable and counting calls while the
// hot path runs.
#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cstdlib>

#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "learner/ddpg.h"

// Under ASan or TSan the sanitizer owns malloc: replacing it would bypass
// the sanitizer's allocator (ASan reports the mismatched frees). Count with
// the sanitizers' own allocation hook instead; without a sanitizer,
// interpose malloc and friends here. (The tsan preset hides
// __SANITIZE_THREAD__ from protobuf's headers and defines AIRDROP_TSAN
// instead: cmake/Sanitizers.cmake.)
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || defined(AIRDROP_TSAN)
#define AIRDROP_COUNT_WITH_SANITIZER_HOOKS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define AIRDROP_COUNT_WITH_SANITIZER_HOOKS 1
#endif
#endif

#ifdef AIRDROP_COUNT_WITH_SANITIZER_HOOKS
// From compiler-rt's sanitizer/allocator_interface.h, which GCC does not
// ship; libasan and libtsan export it.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             size_t),
                                                         void (*free_hook)(const volatile void*));
#else
extern "C" void* __libc_malloc(size_t size);
extern "C" void* __libc_calloc(size_t n, size_t size);
extern "C" void* __libc_realloc(void* p, size_t size);
extern "C" void* __libc_memalign(size_t alignment, size_t size);
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
inline void Count() {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

#ifdef AIRDROP_COUNT_WITH_SANITIZER_HOOKS
namespace {
void OnMalloc(const volatile void*, size_t) { Count(); }
void OnFree(const volatile void*) {}
// Installed before main, so every allocation of the tests is seen.
[[maybe_unused]] const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(OnMalloc, OnFree);
}  // namespace
#else
extern "C" {
void* malloc(size_t size) {
  Count();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  Count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  Count();
  return __libc_realloc(p, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  Count();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;
}
void* aligned_alloc(size_t alignment, size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
}
#endif

namespace airdrop {
namespace {

class CountAllocations {
 public:
  CountAllocations() {
    g_allocations = 0;
    g_counting = true;
  }
  ~CountAllocations() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

TEST(MlpAllocation, InterposerSeesAllocations) {
  CountAllocations counter;
  void* p = std::malloc(64);
  std::free(p);
  auto* q = new std::vector<int>(100);
  delete q;
  EXPECT_GE(counter.count(), 2);  // otherwise the tests below prove nothing
}

TEST(MlpAllocation, ForwardBackwardAdamDoNotAllocate) {
  Rng rng(1);
  Mlp net = Mlp::Make(4, {32, 64, 64, 64}, Activation::kRelu, 1, Activation::kIdentity, 64, rng);
  Adam opt(net, {});
  Matrix x = Matrix::Random(4, 64), g = Matrix::Random(1, 64), small = Matrix::Random(4, 7);
  Matrix g_small = Matrix::Random(1, 7);
  net.Forward(x);  // warm up
  CountAllocations counter;
  for (int i = 0; i < 10; ++i) {
    net.Forward(x);
    net.Backward(g, true, true);
    opt.Step(&net);
    net.Forward(small);
    net.Backward(g_small, true, false);
  }
  EXPECT_EQ(counter.count(), 0);
}

TEST(MlpAllocation, DdpgUpdateDoesNotAllocate) {
  DdpgOptions o;
  o.state_dim = 3;
  o.actor_hidden = {32, 64, 64};
  o.critic_hidden = {32, 64, 64, 64};
  o.max_batch = 64;
  Ddpg ddpg(o);
  std::vector<float> s(64 * 3, 0.1f), s2(64 * 3, 0.2f), a(64, 0.3f), r(64, 0.5f), w(64, 1.0f);
  std::vector<uint8_t> t(64, 0);
  TrainingBatch b{64, 3, s.data(), a.data(), r.data(), s2.data(), t.data(), w.data()};
  std::vector<float> td(64);
  UpdateStats stats;
  ASSERT_TRUE(ddpg.Update(b, &td, &stats).ok());
  CountAllocations counter;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(ddpg.Update(b, &td, &stats).ok());
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace airdrop
