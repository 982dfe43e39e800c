#include "spy/app.h"

#include <cstdio>
#include <exception>
#include <utility>

namespace airdrop::dds::spy {

SpyApp::SpyApp(SpyOptions options, std::ostream& out) : options_(std::move(options)), out_(out) {}

int SpyApp::run() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) {
      return 0;
    }
    try {
      spy_ = std::make_unique<Spy>(options_, out_);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "airdrop-spy: %s\n", error.what());
      return 1;
    }
  }
  spy_->Run();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    spy_.reset();
  }
  out_.flush();
  return 0;
}

void SpyApp::stop() {
  const std::lock_guard<std::mutex> lock(mutex_);
  stopped_ = true;
  if (spy_) {
    spy_->Stop();
  }
}

}  // namespace airdrop::dds::spy
