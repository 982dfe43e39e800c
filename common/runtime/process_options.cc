#include "common/runtime/process_options.h"

#include <cctype>

namespace airdrop {

std::string RunIdProblem(const std::string& run_id) {
  if (run_id.empty()) return "the run id is empty; use 1..64 letters, digits, '_', '-' and '.'";
  if (run_id.size() > 64) return "run id '" + run_id + "' is longer than 64 characters";
  for (char c : run_id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) {
      return "run id '" + run_id + "' has the character '" + std::string(1, c) +
             "'; use letters, digits, '_', '-' and '.'";
    }
  }
  return "";
}

}  // namespace airdrop
