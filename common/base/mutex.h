// Mutex, MutexLock and CondVar: std::mutex and std::condition_variable with
// Clang's thread-safety annotations, so that the compiler checks that every
// member marked GUARDED_BY(mutex_) is touched only with mutex_ held, and
// that a method marked REQUIRES(mutex_) is called only with it held
// (clang++ -Wthread-safety; deploy/check_thread_safety.sh runs it over every
// source that includes this header, as the CTest
// tidy.ThreadSafetyAnnotationsHold). On GCC the annotations expand to
// nothing and the classes are the std ones.
//
// Waiting: CondVar waits with a predicate and a deadline or timeout on a
// Mutex the caller holds (a MutexLock). The predicate runs with the mutex
// held, but the analysis does not know that inside a lambda; a predicate
// that reads guarded members says so itself:
//   changed_.WaitFor(mutex_, timeout, [&]() REQUIRES(mutex_) { return closed_; });
// A wait that a std::stop_token must end needs std::condition_variable_any,
// which takes a Mutex directly (it is BasicLockable: lock(), unlock()).
//
// Thread-safety: Mutex and CondVar are what threads share; a MutexLock
// belongs to the thread that made it.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <utility>

#if defined(__clang__)
#define AIRDROP_THREAD_ANNOTATION_(x) __attribute__((x))
#else
#define AIRDROP_THREAD_ANNOTATION_(x)
#endif

// A type that is a lock (Mutex).
#define CAPABILITY(x) AIRDROP_THREAD_ANNOTATION_(capability(x))
// An RAII type that holds a lock for its lifetime (MutexLock).
#define SCOPED_CAPABILITY AIRDROP_THREAD_ANNOTATION_(scoped_lockable)
// A member read or written only with the lock held.
#define GUARDED_BY(x) AIRDROP_THREAD_ANNOTATION_(guarded_by(x))
// A pointer member whose pointee is read or written only with the lock held.
#define PT_GUARDED_BY(x) AIRDROP_THREAD_ANNOTATION_(pt_guarded_by(x))
// A function called only with the locks held (a ...Locked helper).
#define REQUIRES(...) AIRDROP_THREAD_ANNOTATION_(requires_capability(__VA_ARGS__))
// A function called only without the locks held (it takes them).
#define EXCLUDES(...) AIRDROP_THREAD_ANNOTATION_(locks_excluded(__VA_ARGS__))
// A function that takes the lock and returns holding it.
#define ACQUIRE(...) AIRDROP_THREAD_ANNOTATION_(acquire_capability(__VA_ARGS__))
// A function that releases a lock held on entry.
#define RELEASE(...) AIRDROP_THREAD_ANNOTATION_(release_capability(__VA_ARGS__))
// Turns the analysis off for one function: for a locking pattern it cannot
// follow. Say why next to it.
#define NO_THREAD_SAFETY_ANALYSIS AIRDROP_THREAD_ANNOTATION_(no_thread_safety_analysis)

namespace airdrop {

class CAPABILITY("mutex") Mutex {
 public:
  Mutex() = default;
  Mutex(const Mutex&) = delete;
  Mutex& operator=(const Mutex&) = delete;

  void Lock() ACQUIRE() { mutex_.lock(); }
  void Unlock() RELEASE() { mutex_.unlock(); }
  // BasicLockable, for std::condition_variable_any and std::unique_lock.
  void lock() ACQUIRE() { mutex_.lock(); }
  void unlock() RELEASE() { mutex_.unlock(); }

 private:
  friend class CondVar;
  std::mutex mutex_;
};

// Holds `mutex` from construction to destruction.
class SCOPED_CAPABILITY MutexLock {
 public:
  explicit MutexLock(Mutex& mutex) ACQUIRE(mutex) : mutex_(mutex) { mutex_.Lock(); }
  ~MutexLock() RELEASE() { mutex_.Unlock(); }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

 private:
  Mutex& mutex_;
};

// A std::condition_variable over a Mutex. Each wait releases the mutex
// while blocked and holds it again when it returns, calling `ready` only
// with it held.
class CondVar {
 public:
  CondVar() = default;
  CondVar(const CondVar&) = delete;
  CondVar& operator=(const CondVar&) = delete;

  // Waits until ready() or `deadline`; returns ready().
  template <typename Clock, typename Duration, typename Ready>
  bool WaitUntil(Mutex& mutex, const std::chrono::time_point<Clock, Duration>& deadline,
                 Ready ready) REQUIRES(mutex) {
    Adopted lock(mutex);
    return cv_.wait_until(lock.lock, deadline, std::move(ready));
  }
  // Waits until ready() or for `timeout`; returns ready().
  template <typename Rep, typename Period, typename Ready>
  bool WaitFor(Mutex& mutex, const std::chrono::duration<Rep, Period>& timeout, Ready ready)
      REQUIRES(mutex) {
    Adopted lock(mutex);
    return cv_.wait_for(lock.lock, timeout, std::move(ready));
  }

  void NotifyOne() { cv_.notify_one(); }
  void NotifyAll() { cv_.notify_all(); }

 private:
  // The caller's hold on the mutex lent to std::condition_variable, which
  // wants a std::unique_lock: it takes the lock over without locking and
  // gives it back without unlocking, even when ready() throws.
  struct Adopted {
    explicit Adopted(Mutex& mutex) : lock(mutex.mutex_, std::adopt_lock) {}
    ~Adopted() { lock.release(); }
    Adopted(const Adopted&) = delete;
    Adopted& operator=(const Adopted&) = delete;
    std::unique_lock<std::mutex> lock;
  };

  std::condition_variable cv_;
};

}  // namespace airdrop
