#include "bamddpg/learning/ensemble.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace bamddpg {

void EnsembleConfig::validate() const {
  if (members < 1) throw std::invalid_argument("ensemble: members = " + std::to_string(members) + " (need at least 1)");
  if (threads < 0) throw std::invalid_argument("ensemble: threads = " + std::to_string(threads) + " is negative");
  if (act_threads < 0) {
    throw std::invalid_argument("ensemble: act_threads = " + std::to_string(act_threads) + " is negative");
  }
  member.validate();
}

uint64_t deriveSeed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace {
// `requested` threads, or one per core when 0; never more than one per member.
int threadCount(int requested, int members) {
  const int threads = requested == 0 ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : requested;
  return std::min(threads, members);
}
}  // namespace

Ensemble::Ensemble(const EnsembleConfig& config)
    : config_(config),
      stats_(static_cast<size_t>(std::max(config.members, 0))),
      totals_(stats_.size()),
      member_actions_(Matrix::Zero(std::max(config.member.action_size, 1), std::max(config.members, 1))) {
  config_.validate();
  const int workers = threadCount(config_.threads, config_.members);
  for (int i = 0; i < config_.members; ++i) {
    members_.push_back(
        std::make_unique<DdpgMember>(config_.member, deriveSeed(config_.seed, static_cast<uint64_t>(i))));
  }
  for (int w = 0; w < workers; ++w) scratch_.push_back(members_.front()->makeLearnScratch());
  scheduler_ = std::make_unique<UpdateScheduler>(
      workers, config_.members, DdpgMember::kStagingSlots, [this](int i, int slot, int worker) {
        const auto m = static_cast<size_t>(i);
        stats_[m] = members_[m]->learn(slot, scratch_[static_cast<size_t>(worker)]);
        totals_[m].add(stats_[m]);
      });
}

DdpgMember& Ensemble::member(int i) {
  scheduler_->waitMember(i);
  return *members_[static_cast<size_t>(i)];
}

const DdpgMember& Ensemble::member(int i) const {
  scheduler_->waitMember(i);
  return *members_[static_cast<size_t>(i)];
}

void Ensemble::waitForMember(int i) const {
  checkMember(i);
  scheduler_->waitMember(i);
}

void Ensemble::synchronize() const { scheduler_->waitAll(); }

const std::vector<UpdateStats>& Ensemble::stats() const {
  synchronize();
  return stats_;
}

UpdateTotals Ensemble::takeUpdateTotals() {
  synchronize();
  UpdateTotals sum;
  for (UpdateTotals& t : totals_) {
    sum.add(t);
    t = UpdateTotals{};
  }
  return sum;
}

void Ensemble::checkMember(int member_index) const {
  if (member_index < 0 || member_index >= size()) {
    throw std::out_of_range("ensemble: no member " + std::to_string(member_index) + " in " + std::to_string(size()));
  }
}

void Ensemble::act(int member_index, const Scalar* state, Scalar* action) {
  checkMember(member_index);
  member(member_index).act(state, action);
}

void Ensemble::actOnline(int member_index, const Scalar* state, Scalar* action) {
  checkMember(member_index);
  member(member_index).actOnline(state, action);
}

int Ensemble::actThreads() const {
  if (config_.act_threads > 0) return std::min(config_.act_threads, size());
  const size_t bytes = static_cast<size_t>(members_.front()->actor().numParams()) * sizeof(Scalar) * members_.size();
  return bytes > kSharedActBytes ? threadCount(0, size()) : 1;
}

void Ensemble::aggregateAct(const Scalar* state, Scalar* mean, Scalar* spread) {
  synchronize();
  if (!act_team_) act_team_ = std::make_unique<ParallelFor>(actThreads() - 1);
  act_team_->run(size(), [&](int i) { members_[static_cast<size_t>(i)]->act(state, member_actions_.col(i).data()); });
  Eigen::Map<Vector> mean_out(mean, actionSize());
  mean_out = member_actions_.rowwise().mean();
  if (spread != nullptr) {
    Eigen::Map<Vector> spread_out(spread, actionSize());
    spread_out = (member_actions_.colwise() - mean_out).rowwise().squaredNorm() / static_cast<Scalar>(size());
    spread_out = spread_out.cwiseSqrt();
  }
}

void Ensemble::updateAll(const CentralReplay& replay, int first) {
  checkMember(first);
  for (int k = 0; k < size(); ++k) update((first + k) % size(), replay);
}

void Ensemble::update(int member_index, const CentralReplay& replay) {
  checkMember(member_index);
  const int slot = scheduler_->acquireSlot(member_index);
  members_[static_cast<size_t>(member_index)]->stage(replay.buffer(), replay.sampler(), member_index, slot);
  scheduler_->submit(member_index);
}

bool Ensemble::updateAhead(int member_index, const CentralReplay& replay) {
  checkMember(member_index);
  const int slot = scheduler_->acquireSlot(member_index);
  const bool staged = members_[static_cast<size_t>(member_index)]->stageAvoiding(
      replay.buffer(), replay.sampler(), member_index, slot, [&replay](Index s) { return replay.announced(s); });
  if (staged) scheduler_->submit(member_index);
  return staged;
}

}  // namespace bamddpg
