// The spy as an app object for common/runtime/shutdown.h's RunApp, which
// turns SIGINT and SIGTERM into stop(). run() creates the Spy, so that Fast
// DDS starts its threads after RunApp has blocked the signals (every thread
// inherits the mask).
//
// Thread-safety: stop() may be called from any thread, before or during
// run(); run() is called once.
#pragma once

#include <memory>
#include <mutex>
#include <ostream>

#include "spy/spy.h"

namespace airdrop::dds::spy {

class SpyApp {
 public:
  // `out` receives the lines and must outlive the app.
  SpyApp(SpyOptions options, std::ostream& out);

  // Prints until stop(), the count or the duration (Spy::Run). Returns 0, or
  // 1 if a DDS entity cannot be created (the reason is printed on stderr).
  int run();
  void stop();

 private:
  const SpyOptions options_;
  std::ostream& out_;
  std::mutex mutex_;
  bool stopped_ = false;      // guarded by mutex_
  std::unique_ptr<Spy> spy_;  // written by run() under mutex_
};

}  // namespace airdrop::dds::spy
