#include "learner/training_log.h"

#include <cstdio>
#include <sstream>

#include "common/base/parse.h"

namespace airdrop {

namespace {

// The byte length of the part of a CSV to keep on resume: the header, then
// the complete rows for which keep(index, row) is true, stopping at the
// first it rejects. keep may fail to reject the file.
template <typename Keep>
StatusOr<size_t> KeptPrefix(const std::string& path, const std::string& text,
                            std::string_view header, Keep keep) {
  if (text.compare(0, header.size(), header) != 0) {
    return Status::Error("cannot resume " + path + ": its header is not " +
                         std::string(header.substr(0, header.size() - 1)));
  }
  size_t offset = header.size();
  for (uint64_t index = 0;; ++index) {
    const size_t end = text.find('\n', offset);
    if (end == std::string::npos) {
      break;  // no further complete row (a partial one is dropped)
    }
    StatusOr<bool> kept = keep(index, std::string_view(text).substr(offset, end - offset));
    if (!kept.ok()) {
      return kept.status();
    }
    if (!*kept) {
      break;
    }
    offset = end + 1;
  }
  return offset;
}

// Field `column` (0-based) of a CSV row, or nullopt.
std::optional<std::string> Field(std::string_view row, int column) {
  size_t begin = 0;
  for (int i = 0; i < column; ++i) {
    begin = row.find(',', begin);
    if (begin == std::string_view::npos) {
      return std::nullopt;
    }
    ++begin;
  }
  const size_t end = row.find(',', begin);
  return std::string(row.substr(begin, end == std::string_view::npos ? end : end - begin));
}

// A CSV field as a T (common/base/parse.h), or nullopt.
template <typename T>
std::optional<T> ParseField(const std::optional<std::string>& text) {
  return text ? ParseNumber<T>(*text) : std::nullopt;
}

}  // namespace

StatusOr<EpisodeLog> EpisodeLog::Open(const std::string& path, int window) {
  EpisodeLog log;
  log.window_ = window;
  if (!path.empty()) {
    auto file = AppendFile::Create(path);
    if (!file.ok()) {
      return file.status();
    }
    log.file_ = std::move(file.value());
    if (Status s = log.file_.Append(kHeader); !s.ok()) {
      return s;
    }
  }
  return log;
}

StatusOr<EpisodeLog> EpisodeLog::Resume(const std::string& path, uint64_t episodes, int window) {
  std::string text;
  if (Status s = ReadFile(path, &text); !s.ok()) {
    return Status::Error("cannot resume the episode log: " + s.message());
  }
  EpisodeLog log;
  log.window_ = window;
  auto keep = [&](uint64_t index, std::string_view row) -> StatusOr<bool> {
    if (index >= episodes) {
      return false;
    }
    const std::string where = path + " row " + std::to_string(index + 1);
    const auto episode = ParseField<uint64_t>(Field(row, 0));
    const auto win = ParseField<uint64_t>(Field(row, 4));
    const auto reward = ParseField<double>(Field(row, 5));
    if (!episode || !win || !reward) {
      return Status::Error("cannot resume " + where + ": malformed row");
    }
    if (*episode != index) {
      return Status::Error("cannot resume " + where + ": episode " + std::to_string(*episode) +
                           ", expected " + std::to_string(index));
    }
    log.Count(*win != 0, *reward);
    return true;
  };
  auto kept = KeptPrefix(path, text, kHeader, keep);
  if (!kept.ok()) {
    return kept.status();
  }
  if (log.episodes_ != episodes) {
    return Status::Error("cannot resume " + path + ": it holds " + std::to_string(log.episodes_) +
                         " complete rows, the checkpoint " + std::to_string(episodes) +
                         " episodes");
  }
  auto file = AppendFile::OpenAfter(path, *kept);
  if (!file.ok()) {
    return file.status();
  }
  log.file_ = std::move(file.value());
  return log;
}

void EpisodeLog::Count(bool win, double total_reward) {
  ++episodes_;
  wins_ += win ? 1 : 0;
  recent_.push_back(win ? 1 : 0);
  recent_wins_ += win ? 1 : 0;
  recent_rewards_.push_back(total_reward);
  recent_reward_sum_ += total_reward;
  if (static_cast<int>(recent_.size()) > window_) {
    recent_wins_ -= recent_.front();
    recent_.pop_front();
    recent_reward_sum_ -= recent_rewards_.front();
    recent_rewards_.pop_front();
  }
}

void EpisodeLog::Add(const EpisodeRow& row, uint64_t env_steps, uint64_t updates,
                     double critic_loss, double beta, double wall_seconds) {
  const bool win = row.outcome == Outcome::kWin;
  Count(win, row.total_reward);
  if (file_.is_open()) {
    static const char* kOutcome[] = {"running", "win", "out_of_bounds", "timeout"};
    char line[384];
    const int n = std::snprintf(
        line, sizeof(line), "%llu,%u,%d,%s,%d,%.6f,%llu,%llu,%.6g,%.5f,%.4f,%.6f,%.3f\n",
        static_cast<unsigned long long>(row.episode), row.actor, row.steps,
        kOutcome[static_cast<int>(row.outcome)], win ? 1 : 0, row.total_reward,
        static_cast<unsigned long long>(env_steps), static_cast<unsigned long long>(updates),
        critic_loss, beta, recent_win_rate(), recent_mean_reward(), wall_seconds);
    AIRDROP_CHECK(n > 0 && static_cast<size_t>(n) < sizeof(line));
    if (Status s = file_.Append(std::string_view(line, static_cast<size_t>(n))); !s.ok()) {
      write_status_ = s;
    }
  }
}

double EpisodeLog::recent_win_rate() const {
  return recent_.empty() ? 0.0
                         : static_cast<double>(recent_wins_) / static_cast<double>(recent_.size());
}

double EpisodeLog::recent_mean_reward() const {
  return recent_rewards_.empty() ? 0.0
                                 : recent_reward_sum_ / static_cast<double>(recent_rewards_.size());
}

Status EpisodeLog::Flush() {
  Status s = file_.Flush();
  write_status_ = s;
  return s;
}

Status EpisodeLog::Sync() {
  Status s = file_.is_open() ? file_.Sync() : Status::Ok();
  write_status_ = s;
  return s;
}

BestPolicyKeeper::BestPolicyKeeper(const config::RunConfig& cfg, const std::string& csv_path)
    : params_(EnvParams::ForEvaluation(cfg)) {
  every_ = static_cast<uint64_t>(cfg.schedule().validate_every_episodes());
  next_ = every_;
  options_.episodes = cfg.schedule().validate_episodes();
  options_.seed = cfg.schedule().validation_seed();
  keep_best_ = cfg.schedule().keep_best_policy();
  if (every_ > 0 && !csv_path.empty()) {
    auto csv = AppendFile::Create(csv_path);
    if (!csv.ok()) {
      csv_status_ = csv.status();
      return;
    }
    csv_ = std::move(csv.value());
    csv_status_ = csv_.Append(kHeader);
  }
}

StatusOr<BestPolicyKeeper> BestPolicyKeeper::Resume(const config::RunConfig& cfg,
                                                    const std::string& csv_path,
                                                    const model::KeeperStateProto& state,
                                                    uint64_t episodes_done, const Mlp& actor) {
  BestPolicyKeeper keeper(cfg, "");
  if (keeper.every_ > 0 && (state.next_validation_episode() <= episodes_done ||
                            state.next_validation_episode() % keeper.every_ != 0)) {
    return Status::Error("keeper state: next validation at episode " +
                         std::to_string(state.next_validation_episode()) +
                         " does not follow episode " + std::to_string(episodes_done) +
                         " with validation every " + std::to_string(keeper.every_));
  }
  if (keeper.keep_best_ && state.has_best_policy()) {
    auto best = Mlp::FromProto(state.best_policy(), 1);
    if (!best.ok()) {
      return Status::Error("keeper state best policy: " + best.status().message());
    }
    if (!best->SameShape(actor)) {
      return Status::Error("keeper state best policy has another shape than the actor");
    }
    keeper.best_ = actor;
    keeper.best_->CopyParamsFrom(*best);
  }
  keeper.next_ = keeper.every_ > 0 ? state.next_validation_episode() : 0;
  keeper.best_win_rate_ = state.best_win_rate();
  keeper.best_episode_ = state.best_episode();
  keeper.last_win_rate_ = state.last_win_rate();
  for (const auto& point : state.history()) {
    keeper.history_.emplace_back(point.wall_seconds(), point.win_rate());
  }
  if (keeper.every_ > 0 && !csv_path.empty()) {
    std::string text;
    if (Status s = ReadFile(csv_path, &text); !s.ok()) {
      return Status::Error("cannot resume the validation log: " + s.message());
    }
    auto keep = [&](uint64_t, std::string_view row) -> StatusOr<bool> {
      const auto episode = ParseField<uint64_t>(Field(row, 0));
      if (!episode) {
        return Status::Error("cannot resume " + csv_path + ": malformed row \"" + std::string(row) +
                             "\"");
      }
      return *episode <= episodes_done;
    };
    auto kept = KeptPrefix(csv_path, text, kHeader, keep);
    if (!kept.ok()) {
      return kept.status();
    }
    auto csv = AppendFile::OpenAfter(csv_path, *kept);
    if (!csv.ok()) {
      return csv.status();
    }
    keeper.csv_ = std::move(csv.value());
  }
  return keeper;
}

model::KeeperStateProto BestPolicyKeeper::ToProto() const {
  model::KeeperStateProto state;
  if (best_) {
    *state.mutable_best_policy() = best_->ToProto();
  }
  state.set_best_win_rate(best_win_rate_);
  state.set_best_episode(best_episode_);
  state.set_last_win_rate(last_win_rate_);
  state.set_next_validation_episode(next_);
  for (const auto& [seconds, rate] : history_) {
    model::ValidationPointProto* point = state.add_history();
    point->set_wall_seconds(seconds);
    point->set_win_rate(rate);
  }
  return state;
}

Status BestPolicyKeeper::Flush() {
  if (!csv_status_.ok() && !csv_.is_open()) {
    return csv_status_;  // the file never opened
  }
  csv_status_ = csv_.Flush();
  return csv_status_;
}

Status BestPolicyKeeper::Sync() {
  if (Status s = Flush(); !s.ok() || !csv_.is_open()) {
    return s;
  }
  csv_status_ = csv_.Sync();
  return csv_status_;
}

Mlp BestPolicyKeeper::ChoosePolicy(const Mlp& last, std::string* source) const {
  Mlp policy = last;
  *source = "final";
  if (best_) {
    policy.CopyParamsFrom(*best_);
    char buf[128];
    std::snprintf(buf, sizeof(buf), "best validation %.4f at episode %llu", best_win_rate_,
                  static_cast<unsigned long long>(best_episode_));
    *source = buf;
  }
  return policy;
}

double BestPolicyKeeper::first_time_at_or_above(double rate) const {
  for (const auto& [seconds, win_rate] : history_) {
    if (win_rate >= rate) {
      return seconds;
    }
  }
  return -1.0;
}

bool BestPolicyKeeper::MaybeValidate(uint64_t episodes_done, Mlp* policy, uint64_t updates,
                                     double wall_seconds) {
  if (pending_.valid() && pending_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    Settle();
  }
  if (every_ == 0 || episodes_done < next_) {
    return false;
  }
  while (next_ <= episodes_done) {
    next_ += every_;
  }
  if (!async_) {
    Record(Evaluate(params_, options_, MlpPolicy(policy)), episodes_done, updates, wall_seconds,
           *policy);
    return true;
  }
  // One validation at a time, in order: the previous one is recorded first.
  Settle();
  auto snapshot = std::make_shared<Mlp>(*policy);
  pending_episode_ = episodes_done;
  pending_updates_ = updates;
  pending_wall_ = wall_seconds;
  pending_policy_ = snapshot;
  pending_ = std::async(std::launch::async, [params = params_, options = options_, snapshot] {
    return Evaluate(params, options, MlpPolicy(snapshot.get()));
  });
  return true;
}

void BestPolicyKeeper::Settle() {
  if (!pending_.valid()) return;
  const EvalResult r = pending_.get();
  Record(r, pending_episode_, pending_updates_, pending_wall_, *pending_policy_);
  pending_policy_.reset();
}

void BestPolicyKeeper::Record(const EvalResult& r, uint64_t episodes_done, uint64_t updates,
                              double wall_seconds, const Mlp& policy) {
  last_win_rate_ = r.win_rate;
  history_.emplace_back(wall_seconds, r.win_rate);
  // Ties go to the later policy: it has trained longer on more data.
  if (r.win_rate >= best_win_rate_) {
    best_win_rate_ = r.win_rate;
    best_episode_ = episodes_done;
    if (keep_best_) {
      best_ = policy;
    }
  }
  if (csv_.is_open()) {
    std::ostringstream row;
    row << episodes_done << ',' << updates << ',' << r.win_rate << ',' << best_win_rate_ << ','
        << wall_seconds << '\n';
    Status s = csv_.Append(row.str());
    if (s.ok()) {
      s = csv_.Flush();
    }
    if (!s.ok() && csv_status_.ok()) {
      csv_status_ = s;
    }
  }
}

}  // namespace airdrop
