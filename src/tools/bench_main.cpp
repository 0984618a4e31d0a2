// bamddpg_bench: speed of the learning core, one "key: value" line per figure.
//
// The configuration is the one of the speed issue: obs 29, actions 3, actor 29-300-600-3,
// critic (29+3)-300-600-1, batch 64, Adam, tau 0.001, gamma 0.99, replay capacity 100000 filled
// with random transitions, N = 5 members, one update per member per step. The torcs_defaults_
// figures are the TORCS training defaults' update (config/train_torcs.yaml: 3 members, 128-128
// networks, TD3's twin critics, target noise and policy delay 2) on the same replay.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>
#include <vector>

#include "bamddpg/learning/ensemble.h"
#include "flags.h"

using namespace bamddpg;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kState = 29;
constexpr int kAction = 3;

EnsembleConfig benchEnsemble(int members, int threads, int batch) {
  EnsembleConfig c;
  c.members = members;
  c.threads = threads;
  c.seed = 1;
  c.member.state_size = kState;
  c.member.action_size = kAction;
  c.member.actor_hidden = {300, 600};
  c.member.critic_hidden = {300, 600};
  c.member.batch_size = batch;
  c.member.tau = 0.001;
  c.member.gamma = 0.99;
  return c;
}

// The TORCS training defaults' members (config/train_torcs.yaml).
EnsembleConfig torcsDefaultsEnsemble(int threads, int batch) {
  EnsembleConfig c = benchEnsemble(3, threads, batch);
  c.member.actor_hidden = {128, 128};
  c.member.critic_hidden = {128, 128};
  c.member.tau = 0.005;
  c.member.actor_preactivation_penalty = 0.01;
  c.member.twin_critics = true;
  c.member.target_noise = 0.2;
  c.member.target_noise_clip = 0.5;
  c.member.policy_delay = 2;
  return c;
}

void fillRandom(CentralReplay& replay, Index count) {
  Rng rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> s(kState), a(kAction), s2(kState);
  for (Index k = 0; k < count; ++k) {
    for (float& v : s) v = u(rng);
    for (float& v : a) v = u(rng);
    for (float& v : s2) v = u(rng);
    replay.store(TransitionView{s.data(), a.data(), u(rng), s2.data(), k % 100 == 0});
  }
}

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// FLOP of one member update, counting 2 per multiply-add of every matrix product:
// F(net) = 2 * batch * sum(in * out) is one forward pass; a backward pass with weight gradients
// costs F for dW plus F minus the first layer for the gradients flowing down; the actor step
// needs only the critic's input gradient (F, no dW).
// update = target actor F_a + per critic (target F_c + forward F_c + backward 2 F_c - first_c)
//        + once per policy_delay: actor F_a + critic F_c + critic input gradient F_c
//          + actor backward (2 F_a - first_a).
double updateFlop(const DdpgConfig& c) {
  auto forward = [&](const MlpShape& s) {
    double sum = 0;
    for (int l = 0; l < s.numLayers(); ++l) sum += double(s.layer_sizes[l]) * s.layer_sizes[l + 1];
    return 2.0 * c.batch_size * sum;
  };
  auto first = [&](const MlpShape& s) { return 2.0 * c.batch_size * s.layer_sizes[0] * s.layer_sizes[1]; };
  const double fa = forward(c.actorShape()), fc = forward(c.criticShape());
  const double critics = c.twin_critics ? 2 : 1;
  return fa + critics * (4 * fc - first(c.criticShape())) + (3 * fa + 2 * fc - first(c.actorShape())) / c.policy_delay;
}

// Member updates per second of an ensemble, over about `duration` seconds.
double memberUpdatesPerSecond(const EnsembleConfig& config, double duration, const CentralReplay& replay) {
  const int members = config.members;
  Ensemble ensemble(config);
  for (int warm = 0; warm < 3; ++warm) ensemble.updateAll(replay);
  ensemble.synchronize();
  long steps = 0;
  const auto start = Clock::now();
  while (seconds(Clock::now() - start) < duration) {
    ensemble.updateAll(replay);
    ++steps;
  }
  ensemble.synchronize();  // count only finished updates
  return steps * members / seconds(Clock::now() - start);
}

// GFLOP/s of Eigen's single-threaded products at exactly the shapes of one update.
double gemmGflops(const DdpgConfig& c, double duration) {
  struct Product {
    Matrix lhs, rhs, out;
    int kind;  // 0: W X, 1: G X^T, 2: W^T G
  };
  std::vector<Product> products;
  for (const MlpShape& s : {c.actorShape(), c.criticShape()}) {
    for (int l = 0; l < s.numLayers(); ++l) {
      const int in = s.layer_sizes[l], out = s.layer_sizes[l + 1], b = c.batch_size;
      products.push_back({Matrix::Random(out, in), Matrix::Random(in, b), Matrix(out, b), 0});
      products.push_back({Matrix::Random(out, b), Matrix::Random(in, b), Matrix(out, in), 1});
      products.push_back({Matrix::Random(out, in), Matrix::Random(out, b), Matrix(in, b), 2});
    }
  }
  double flop_per_round = 0;
  for (const Product& p : products) {
    const double m = p.out.rows(), n = p.out.cols();
    const double k = p.kind == 1 ? p.lhs.cols() : (p.kind == 0 ? p.lhs.cols() : p.lhs.rows());
    flop_per_round += 2 * m * n * k;
  }
  long rounds = 0;
  const auto start = Clock::now();
  double elapsed = 0;
  while (elapsed < duration) {
    for (Product& p : products) {
      if (p.kind == 0) p.out.noalias() = p.lhs * p.rhs;
      if (p.kind == 1) p.out.noalias() = p.lhs * p.rhs.transpose();
      if (p.kind == 2) p.out.noalias() = p.lhs.transpose() * p.rhs;
    }
    ++rounds;
    elapsed = seconds(Clock::now() - start);
  }
  return flop_per_round * rounds / elapsed / 1e9;
}

// The same products on `threads` threads at once, each its own copies: the GFLOP/s they reach
// together, where the cores share the L3, the memory and the power budget as the update's
// workers do (the one-thread figure times the threads is the roofline the efficiency uses).
double concurrentGemmGflops(const DdpgConfig& c, double duration, int threads) {
  std::vector<double> rates(static_cast<size_t>(threads));
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    workers.emplace_back([&, t] { rates[static_cast<size_t>(t)] = gemmGflops(c, duration); });
  }
  for (std::thread& w : workers) w.join();
  double sum = 0;
  for (double r : rates) sum += r;
  return sum;
}

// Nanoseconds to draw one minibatch from a member's subsample and copy its records into the
// member's staging slot (DdpgMember::stage, the sampling part of an update), from a full buffer of
// `capacity` transitions.
double sampleNanoseconds(Index capacity, int batch, double duration) {
  ReplayConfig rc;
  rc.capacity = capacity;
  rc.subsample_ratio = 0.5;
  CentralReplay replay(rc, kState, kAction, 1, 5);
  fillRandom(replay, capacity);
  DdpgMember member(benchEnsemble(1, 1, batch).member, 1);
  long rounds = 0;
  const auto start = Clock::now();
  while (seconds(Clock::now() - start) < duration) {
    for (int r = 0; r < 256; ++r) member.stage(replay.buffer(), replay.sampler(), 0, r % DdpgMember::kStagingSlots);
    rounds += 256;
  }
  return seconds(Clock::now() - start) / rounds * 1e9;
}

// Latency of the aggregated action for one state, its members acting on `threads` threads: p50
// and p99 in microseconds.
std::pair<double, double> aggregateLatency(int members, int threads, int samples) {
  EnsembleConfig config = benchEnsemble(members, 1, 64);
  config.act_threads = threads;
  Ensemble ensemble(config);
  Rng rng(2);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> state(kState), mean(kAction), spread(kAction);
  std::vector<double> us;
  us.reserve(static_cast<size_t>(samples));
  for (int i = 0; i < samples + 100; ++i) {
    for (float& v : state) v = u(rng);
    const auto start = Clock::now();
    ensemble.aggregateAct(state.data(), mean.data(), spread.data());
    if (i >= 100) us.push_back(seconds(Clock::now() - start) * 1e6);
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us[us.size() * 99 / 100]};
}

// The TORCS training defaults' update and its roofline (torcs_defaults_ keys).
void printTorcsDefaults(int threads, int batch, double duration, const CentralReplay& replay) {
  const EnsembleConfig defaults = torcsDefaultsEnsemble(threads, batch);
  const double flop = updateFlop(defaults.member);
  const double updates = memberUpdatesPerSecond(defaults, duration, replay);
  const double gflops = gemmGflops(defaults.member, duration / 2);
  const double roofline = gflops * 1e9 * std::min(threads, defaults.members) / flop;
  std::printf("torcs_defaults_config: members 3, actor 29-128-128-3, twin critics 32-128-128-1, policy delay 2\n");
  std::printf("torcs_defaults_update_mflop: %.2f\n", flop / 1e6);
  std::printf("torcs_defaults_member_updates_per_s: %.1f\n", updates);
  std::printf("torcs_defaults_gemm_gflops: %.1f\n", gflops);
  std::printf("torcs_defaults_roofline_member_updates_per_s: %.1f\n", roofline);
  std::printf("torcs_defaults_efficiency: %.3f\n", updates / roofline);
}

int run(int argc, char** argv) {
  tools::Flags flags(argc, argv, {"help"});
  if (flags.flag("help")) {
    std::cout << "usage: bamddpg_bench [--members 5] [--batch 64] [--seconds 3] [--threads 2]\n";
    return 0;
  }
  const int members = flags.number("members", 5);
  const int batch = flags.number("batch", 64);
  const double duration = flags.number("seconds", 3.0);
  const int threads = flags.number("threads", static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  flags.rejectUnknown();
  if (members < 1 || batch < 1 || threads < 1 || !(duration > 0)) {
    throw std::invalid_argument("--members, --batch, --threads and --seconds must be positive");
  }

  ReplayConfig rc;
  rc.capacity = 100000;
  rc.subsample_ratio = 0.5;
  CentralReplay replay(rc, kState, kAction, 30, 5);
  fillRandom(replay, rc.capacity);

  const DdpgConfig shape = benchEnsemble(members, threads, batch).member;
  const double flop = updateFlop(shape);
  const double updates = memberUpdatesPerSecond(benchEnsemble(members, threads, batch), duration, replay);
  const double gflops = gemmGflops(shape, duration / 2);
  const double roofline = gflops * 1e9 * std::min(threads, members) / flop;
  std::printf("config: members %d, batch %d, threads %d, actor 29-300-600-3, critic 32-300-600-1\n", members, batch,
              threads);
  std::printf("update_mflop: %.2f\n", flop / 1e6);
  std::printf("member_updates_per_s: %.1f\n", updates);
  std::printf("gemm_gflops: %.1f\n", gflops);
  std::printf("roofline_member_updates_per_s: %.1f\n", roofline);
  std::printf("efficiency: %.3f\n", updates / roofline);
  const int busy = std::min(threads, members);
  const double together = concurrentGemmGflops(shape, duration / 2, busy);
  std::printf("gemm_gflops_%d_threads_together: %.1f\n", busy, together);
  std::printf("efficiency_against_threads_together: %.3f\n", updates / (together * 1e9 / flop));

  // Per-member cost growth, one thread for both so that only the cost of more members shows.
  const double one = memberUpdatesPerSecond(benchEnsemble(1, 1, batch), duration / 2, replay);
  const double thirty = memberUpdatesPerSecond(benchEnsemble(30, 1, batch), duration, replay);
  std::printf("per_member_cost_ratio_n30_vs_n1: %.3f\n", one / thirty);

  printTorcsDefaults(threads, batch, duration, replay);
  const double small = sampleNanoseconds(10000, batch, duration / 3);
  const double large = sampleNanoseconds(1000000, batch, duration / 3);
  std::printf("sample_ns_1e4: %.0f\n", small);
  std::printf("sample_ns_1e6: %.0f\n", large);
  std::printf("sample_cost_ratio_1e6_vs_1e4: %.3f\n", large / small);

  const auto latency = aggregateLatency(10, threads, 5000);
  std::printf("aggregate_act_us_p50: %.1f\n", latency.first);
  std::printf("aggregate_act_us_p99: %.1f\n", latency.second);
  if (threads > 1) {
    const auto alone = aggregateLatency(10, 1, 5000);
    std::printf("aggregate_act_1thread_us_p50: %.1f\n", alone.first);
    std::printf("aggregate_act_1thread_us_p99: %.1f\n", alone.second);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_bench", argc, argv, run); }
