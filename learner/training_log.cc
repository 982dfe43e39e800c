#include "learner/training_log.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/config.h"

namespace airdrop {

StatusOr<EpisodeLog> EpisodeLog::Open(const std::string& path, int window) {
  EpisodeLog log;
  log.window_ = window;
  if (!path.empty()) {
    log.file_ = std::make_unique<std::ofstream>(path);
    if (!*log.file_) return Status::Error("cannot write " + path);
    *log.file_ << "episode,actor,steps,outcome,win,total_reward,env_steps,updates,critic_loss,"
                  "beta,win_rate_recent,reward_recent,wall_seconds\n";
  }
  return log;
}

void EpisodeLog::Add(const EpisodeRow& row, uint64_t env_steps, uint64_t updates,
                     double critic_loss, double beta, double wall_seconds) {
  const bool win = row.outcome == Outcome::kWin;
  ++episodes_;
  wins_ += win ? 1 : 0;
  recent_.push_back(win ? 1 : 0);
  recent_wins_ += win ? 1 : 0;
  recent_rewards_.push_back(row.total_reward);
  recent_reward_sum_ += row.total_reward;
  if (static_cast<int>(recent_.size()) > window_) {
    recent_wins_ -= recent_.front();
    recent_.pop_front();
    recent_reward_sum_ -= recent_rewards_.front();
    recent_rewards_.pop_front();
  }
  if (file_) {
    static const char* kOutcome[] = {"running", "win", "out_of_bounds", "timeout"};
    char line[384];
    std::snprintf(line, sizeof(line), "%llu,%u,%d,%s,%d,%.6f,%llu,%llu,%.6g,%.5f,%.4f,%.6f,%.3f\n",
                  static_cast<unsigned long long>(row.episode), row.actor, row.steps,
                  kOutcome[static_cast<int>(row.outcome)], win ? 1 : 0, row.total_reward,
                  static_cast<unsigned long long>(env_steps), static_cast<unsigned long long>(updates),
                  critic_loss, beta, recent_win_rate(), recent_mean_reward(), wall_seconds);
    *file_ << line;
  }
}

double EpisodeLog::recent_win_rate() const {
  return recent_.empty() ? 0.0 : static_cast<double>(recent_wins_) / static_cast<double>(recent_.size());
}

double EpisodeLog::recent_mean_reward() const {
  return recent_rewards_.empty() ? 0.0 : recent_reward_sum_ / static_cast<double>(recent_rewards_.size());
}

void EpisodeLog::Flush() {
  if (file_) file_->flush();
}

BestPolicyKeeper::BestPolicyKeeper(const config::RunConfig& cfg, const std::string& csv_path)
    : params_(EnvParams::FromConfig(cfg)) {
  every_ = static_cast<uint64_t>(cfg.schedule().validate_every_episodes());
  next_ = every_;
  options_.episodes = cfg.schedule().validate_episodes();
  options_.seed = cfg.schedule().validation_seed();
  keep_best_ = cfg.schedule().keep_best_policy();
  if (every_ > 0 && !csv_path.empty()) {
    csv_ = std::make_unique<std::ofstream>(csv_path);
    *csv_ << "episode,updates,win_rate,best_win_rate,wall_seconds\n";
  }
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
    if (win_rate >= rate) return seconds;
  }
  return -1.0;
}

bool BestPolicyKeeper::MaybeValidate(uint64_t episodes_done, Mlp* policy, uint64_t updates,
                                     double wall_seconds) {
  if (every_ == 0 || episodes_done < next_) return false;
  while (next_ <= episodes_done) next_ += every_;
  const EvalResult r = Evaluate(params_, options_, MlpPolicy(policy));
  last_win_rate_ = r.win_rate;
  history_.emplace_back(wall_seconds, r.win_rate);
  // Ties go to the later policy: it has trained longer on more data.
  if (r.win_rate >= best_win_rate_) {
    best_win_rate_ = r.win_rate;
    best_episode_ = episodes_done;
    if (keep_best_) best_ = *policy;
  }
  if (csv_) {
    *csv_ << episodes_done << ',' << updates << ',' << r.win_rate << ',' << best_win_rate_ << ','
          << wall_seconds << '\n';
    csv_->flush();
  }
  return true;
}

std::string ReportJson(const config::RunConfig& cfg, const RunSummary& s) {
  std::ostringstream o;
  char num[64];
  auto f = [&](double v) {
    std::snprintf(num, sizeof(num), "%.6g", v);
    return std::string(num);
  };
  o << "{\n";
  o << "  \"task\": \"" << config::TaskName(cfg.task()) << "\",\n";
  o << "  \"replay\": \"" << s.replay << "\",\n";
  o << "  \"actors\": " << s.actors << ",\n";
  o << "  \"seed\": " << cfg.seed() << ",\n";
  o << "  \"episodes\": " << s.episodes << ",\n";
  o << "  \"env_steps\": " << s.env_steps << ",\n";
  o << "  \"learner_updates\": " << s.learner_updates << ",\n";
  o << "  \"wall_seconds\": " << f(s.wall_seconds) << ",\n";
  o << "  \"train_win_rate\": " << f(s.train_win_rate) << ",\n";
  o << "  \"policy\": \"" << s.policy_source << "\",\n";
  o << "  \"eval\": " << s.eval.ToJson() << ",\n";
  o << "  \"transitions\": {\"sent\": " << s.transitions.sent << ", \"received\": "
    << s.transitions.received << ", \"dropped\": " << s.transitions.dropped << "},\n";
  if (!s.extra_json.empty()) o << "  " << s.extra_json << ",\n";
  o << "  \"config\": " << config::ToJson(cfg) << "\n";
  o << "}\n";
  return o.str();
}

Status WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) return Status::Error("cannot write " + path);
  f << text;
  return f ? Status::Ok() : Status::Error("write failed: " + path);
}

Status WriteBinaryProto(const std::string& path, const google::protobuf::Message& message) {
  std::ofstream f(path, std::ios::binary);
  if (!f || !message.SerializeToOstream(&f)) return Status::Error("cannot write " + path);
  return Status::Ok();
}

Status ReadBinaryProto(const std::string& path, google::protobuf::Message* message) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::Error("cannot read " + path);
  if (!message->ParseFromIstream(&f)) return Status::Error(path + " is not a valid " + message->GetTypeName());
  return Status::Ok();
}

}  // namespace airdrop
