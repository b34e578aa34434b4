// Data-parallel `ban train` (ban/train/distributed.hpp) with real processes on this machine:
// 2 ranks with batch B end with the weights of 1 rank with batch 2B; a rank killed or frozen
// makes the other exit within the timeout naming it, the checkpoint stays loadable and
// `--resume` on 1 rank continues; ranks started with different options refuse to start.
// Plus the parts without processes: identity from flags and environments, the shard sampler.
// (REQUIRE only: <torch/torch.h> brings glog, whose CHECK macro replaces Catch's.)
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ban/error.hpp"
#include "ban/nn/network.hpp"
#include "ban/train/checkpoint.hpp"
#include "ban/train/distributed.hpp"
#include "support/process.hpp"
#include "support/test_data.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

// A TCP port free right now on the loopback interface.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  socklen_t n = sizeof a;
  REQUIRE(::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) == 0);
  ::close(fd);
  return ntohs(a.sin_port);
}

using ban::test::slurp;
using ban::test::spawn;
using ban::test::wait_for;

// Waits up to `limit` for `pid`; true (and its status) when it ended.
bool wait_up_to(pid_t pid, std::chrono::milliseconds limit, int& status) {
  const auto until = Clock::now() + limit;
  while (Clock::now() < until) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    REQUIRE(r >= 0);
    if (r == pid) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

bool succeeded(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

// The tiny training run both sides of every comparison share.
std::vector<std::string> tiny_run(const std::string& dir, const std::string& name, int64_t batch) {
  return {"train", "--data",   dir,   "--out",   dir + "/" + name + ".pt", "--preset", "tiny", "--window",
          "32",    "--stride", "16",  "--batch", std::to_string(batch),    "--seed",   "5",    "--val-every",
          "0",     "--lr",     "3e-3"};
}

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

std::vector<std::string> rank_flags(int rank, int port, const std::string& timeout = "60") {
  return {"--world-size",   "2",    "--rank", std::to_string(rank), "--master", "127.0.0.1:" + std::to_string(port),
          "--dist-timeout", timeout};
}

// Runs both ranks to the end; returns their statuses, outputs in dir/<name>-rank<r>.txt.
std::vector<int> run_two(const std::string& dir, const std::string& name, const std::vector<std::string>& rank0,
                         const std::vector<std::string>& rank1) {
  const pid_t a = spawn(rank0, dir + "/" + name + "-rank0.txt");
  const pid_t b = spawn(rank1, dir + "/" + name + "-rank1.txt");
  return {wait_for(a), wait_for(b)};
}

std::map<std::string, torch::Tensor> weights(const std::string& path) {
  std::map<std::string, torch::Tensor> out;
  const ban::LoadedModel m = ban::load_checkpoint(path);
  for (const auto& p : m.network.module().named_parameters()) out[p.key()] = p.value().detach().clone();
  return out;
}

double max_difference(const std::map<std::string, torch::Tensor>& a, const std::map<std::string, torch::Tensor>& b) {
  REQUIRE(a.size() == b.size());
  double d = 0;
  for (const auto& [k, v] : a) d = std::max(d, (v - b.at(k)).abs().max().item<double>());
  return d;
}

std::vector<json> log_records(const std::string& path) {
  std::vector<json> out;
  std::stringstream ss(slurp(path));
  for (std::string line; std::getline(ss, line);) out.push_back(json::parse(line));
  return out;
}

// Starts two ranks training without end (checkpoint every step) and waits for step >= 10.
std::vector<pid_t> start_endless_pair(const std::string& dir, const std::string& name, int port,
                                      const std::string& timeout) {
  const auto common = with(tiny_run(dir, name, 4), {"--checkpoint-seconds", "0", "--log", dir + "/" + name + ".jsonl"});
  std::vector<pid_t> pids{spawn(with(common, rank_flags(0, port, timeout)), dir + "/" + name + "-rank0.txt"),
                          spawn(with(common, rank_flags(1, port, timeout)), dir + "/" + name + "-rank1.txt")};
  const auto give_up = Clock::now() + 120s;
  const std::string state = dir + "/" + name + ".pt.train";
  while (Clock::now() < give_up) {
    if (fs::exists(state) && ban::load_checkpoint(state).state->step >= 10) return pids;
    std::this_thread::sleep_for(100ms);
  }
  for (pid_t p : pids) {  // leave nothing running behind a failed test
    ::kill(p, SIGKILL);
    wait_for(p);
  }
  FAIL("the pair did not reach step 10 in 120 s: " << slurp(dir + "/" + name + "-rank0.txt"));
  return pids;
}

std::map<std::string, std::string> g_env;  // the environment resolve_identity sees

const char* env_lookup(const char* name) {
  const auto it = g_env.find(name);
  return it == g_env.end() ? nullptr : it->second.c_str();
}
}  // namespace

TEST_CASE("the process identity comes from flags, the torchrun environment or SLURM's") {
  g_env.clear();
  ban::ProcessIdentity id = ban::resolve_identity(ban::DistributedOptions(), env_lookup);
  REQUIRE(id.world_size == 1);
  REQUIRE(id.source == "single process");

  g_env = {{"WORLD_SIZE", "4"}, {"RANK", "2"}, {"LOCAL_RANK", "0"}, {"MASTER_ADDR", "node7"}, {"MASTER_PORT", "29511"}};
  id = ban::resolve_identity(ban::DistributedOptions(), env_lookup);
  REQUIRE((id.world_size == 4 && id.rank == 2 && id.host == "node7" && id.port == 29511));
  REQUIRE(id.source == "torchrun environment");
  REQUIRE_FALSE(id.agent_store);
  g_env["TORCHELASTIC_USE_AGENT_STORE"] = "True";
  g_env["TORCHELASTIC_RESTART_COUNT"] = "2";
  id = ban::resolve_identity(ban::DistributedOptions(), env_lookup);
  REQUIRE((id.agent_store && id.store_prefix == "/worker/attempt_2"));

  g_env = {{"SLURM_NTASKS", "3"}, {"SLURM_PROCID", "1"}, {"SLURM_LOCALID", "1"}, {"SLURM_JOB_NODELIST", "a01,a02"}};
  id = ban::resolve_identity(ban::DistributedOptions(), env_lookup);
  REQUIRE((id.world_size == 3 && id.rank == 1 && id.local_rank == 1 && id.host == "a01" && id.port == 29500));

  g_env = {{"SLURM_NTASKS", "2"}, {"SLURM_PROCID", "0"}, {"SLURM_JOB_NODELIST", "a[01-02]"}};
  REQUIRE_THROWS_WITH(ban::resolve_identity(ban::DistributedOptions(), env_lookup), Catch::Contains("MASTER_ADDR"));

  g_env.clear();
  id = ban::resolve_identity(ban::DistributedOptions().world_size(2).rank(1).master("[::1]:1234"), env_lookup);
  REQUIRE((id.rank == 1 && id.host == "::1" && id.port == 1234 && id.source == "flags"));
  REQUIRE_THROWS_AS(ban::resolve_identity(ban::DistributedOptions().world_size(2).rank(2).master("h:1"), env_lookup),
                    ban::ArgumentError);
  REQUIRE_THROWS_AS(
      ban::resolve_identity(ban::DistributedOptions().world_size(2).rank(0).master("h:99999"), env_lookup),
      ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::resolve_identity(ban::DistributedOptions().rank(1), env_lookup), ban::ArgumentError);
}

TEST_CASE("the shard sampler: the ranks' batches are the one-process batch of the same shards") {
  std::vector<int64_t> shard;  // 23 windows on 2 shards, unevenly
  for (int64_t i = 0; i < 23; ++i) shard.push_back(i % 3 == 0 ? 1 : 0);
  const ban::ShardSampler one(shard, {0, 1}, 5, 9), r0(shard, {0}, 5, 9), r1(shard, {1}, 5, 9);
  for (int64_t step : {0, 1, 2, 7, 40}) {
    const ban::BatchPlan all = one.plan(step), a = r0.plan(step), b = r1.plan(step);
    std::vector<int64_t> windows = a.windows, slots = a.slots;
    windows.insert(windows.end(), b.windows.begin(), b.windows.end());
    slots.insert(slots.end(), b.slots.begin(), b.slots.end());
    REQUIRE(all.windows == windows);
    REQUIRE(all.slots == slots);
    for (std::size_t k = 0; k < a.windows.size(); ++k) REQUIRE(shard[static_cast<std::size_t>(a.windows[k])] == 0);
    for (std::size_t k = 0; k < b.windows.size(); ++k) REQUIRE(shard[static_cast<std::size_t>(b.windows[k])] == 1);
  }
  REQUIRE(one.plan(0).windows != one.plan(1).windows);
  // One shard: an epoch (here 23 windows, batch 23) is a permutation of every window.
  const ban::ShardSampler whole(std::vector<int64_t>(23, 0), {0}, 23, 9);
  std::vector<int64_t> epoch = whole.plan(3).windows;
  std::sort(epoch.begin(), epoch.end());
  for (int64_t i = 0; i < 23; ++i) REQUIRE(epoch[static_cast<std::size_t>(i)] == i);
  REQUIRE_THROWS_AS(ban::ShardSampler(shard, {0, 2}, 5, 9), ban::DataError);
}

TEST_CASE("2 ranks with batch B end with the weights of 1 rank with batch 2B after 20 steps (also when resumed on 1)") {
  const std::string dir = ban::test::scratch_dir("distributed-equivalence");
  ban::test::write_small_manifest(dir);
  const int port = free_port();
  const auto one = with(tiny_run(dir, "one", 8), {"--max-steps", "20", "--data-shards", "2"});
  const pid_t single = spawn(one, dir + "/one.txt");
  REQUIRE(succeeded(wait_for(single)));
  const auto two = with(tiny_run(dir, "two", 4), {"--max-steps", "20", "--log", dir + "/two.jsonl"});
  const std::vector<int> st = run_two(dir, "two", with(two, rank_flags(0, port)), with(two, rank_flags(1, port)));
  INFO("rank 0: " << slurp(dir + "/two-rank0.txt") << "\nrank 1: " << slurp(dir + "/two-rank1.txt"));
  REQUIRE((succeeded(st[0]) && succeeded(st[1])));

  REQUIRE(ban::load_checkpoint(dir + "/two.pt.train").state->step == 20);
  const auto a = weights(dir + "/one.pt.train"), b = weights(dir + "/two.pt.train");
  const double d = max_difference(a, b);
  INFO("largest weight difference " << d);
  REQUIRE(d < 1e-5);
  // ... and not because nothing moved: a one-shard run of the same global batch ends elsewhere.
  const pid_t other = spawn(with(tiny_run(dir, "plain", 8), {"--max-steps", "20"}), dir + "/plain.txt");
  REQUIRE(succeeded(wait_for(other)));
  REQUIRE(max_difference(a, weights(dir + "/plain.pt.train")) > 1e-4);

  // 10 steps on 2 ranks, resumed on 1 rank with the same shards and global batch: the same 20 steps.
  const auto half = tiny_run(dir, "half", 4);
  const std::vector<int> h = run_two(dir, "half", with(half, with({"--max-steps", "10"}, rank_flags(0, port + 1))),
                                     with(half, with({"--max-steps", "10"}, rank_flags(1, port + 1))));
  REQUIRE((succeeded(h[0]) && succeeded(h[1])));
  const pid_t rest =
      spawn(with(tiny_run(dir, "half", 8), {"--resume", "--max-steps", "20", "--data-shards", "2"}), dir + "/rest.txt");
  INFO("resumed: " << slurp(dir + "/rest.txt"));
  REQUIRE(succeeded(wait_for(rest)));
  REQUIRE(max_difference(a, weights(dir + "/half.pt.train")) < 1e-5);

  // Rank 0 alone logs, with the world size and both ranks' throughput.
  const std::vector<json> log = log_records(dir + "/two.jsonl");
  const auto step = std::find_if(log.begin(), log.end(), [](const json& r) { return r["type"] == "step"; });
  REQUIRE(step != log.end());
  REQUIRE((*step)["world_size"] == 2);
  REQUIRE((*step)["rank_samples_per_second"].size() == 2);
  REQUIRE((*step)["allreduce_bytes"].get<int64_t>() > 0);
  REQUIRE(json::parse(ban::load_checkpoint(dir + "/two.pt.train").info.training_json)["config"]["batch_size"] == 8);
}

TEST_CASE("--pose-prior on 2 ranks fits the prior over both ranks' clips: the prior and weights of 1 rank") {
  const std::string dir = ban::test::scratch_dir("distributed-pose-prior");
  ban::test::write_small_manifest(dir);
  const int port = free_port();
  const pid_t single = spawn(with(tiny_run(dir, "one", 8), {"--max-steps", "5", "--data-shards", "2", "--pose-prior"}),
                             dir + "/one.txt");
  INFO("one rank: " << slurp(dir + "/one.txt"));
  REQUIRE(succeeded(wait_for(single)));
  const auto two = with(tiny_run(dir, "two", 4), {"--max-steps", "5", "--pose-prior"});
  const std::vector<int> st = run_two(dir, "two", with(two, rank_flags(0, port)), with(two, rank_flags(1, port)));
  INFO("rank 0: " << slurp(dir + "/two-rank0.txt") << "\nrank 1: " << slurp(dir + "/two-rank1.txt"));
  REQUIRE((succeeded(st[0]) && succeeded(st[1])));
  // Each rank holds half of the clips: a prior fitted on its own half would differ.
  const ban::LoadedModel a = ban::load_checkpoint(dir + "/one.pt.train"),
                         b = ban::load_checkpoint(dir + "/two.pt.train");
  const ban::nn::PosePrior pa = a.network.ban()->pose_prior(), pb = b.network.ban()->pose_prior();
  REQUIRE(pa.mean.defined());
  REQUIRE(pa.cov.abs().max().item<double>() > 0);
  const double mean_d = (pa.mean - pb.mean).abs().max().item<double>(),
               cov_d = (pa.cov - pb.cov).abs().max().item<double>();
  INFO("prior differences: mean " << mean_d << ", cov " << cov_d);
  REQUIRE(mean_d < 1e-9);
  REQUIRE(cov_d < 1e-9);
  REQUIRE(max_difference(weights(dir + "/one.pt.train"), weights(dir + "/two.pt.train")) < 1e-5);
}

TEST_CASE("a killed or frozen rank stops the other within the timeout, naming it; --resume on 1 rank continues") {
  const std::string dir = ban::test::scratch_dir("distributed-faults");
  ban::test::write_small_manifest(dir);
  for (const int sig : {SIGKILL, SIGSTOP}) {
    const std::string name = sig == SIGKILL ? "killed" : "frozen";
    INFO(name);
    const double timeout = 8;
    std::vector<pid_t> pids = start_endless_pair(dir, name, free_port(), "8");
    const auto at = Clock::now();
    REQUIRE(::kill(pids[1], sig) == 0);
    int status = 0;
    const bool ended = wait_up_to(pids[0], std::chrono::milliseconds(static_cast<int>((timeout + 20) * 1000)), status);
    const double seconds = std::chrono::duration<double>(Clock::now() - at).count();
    ::kill(pids[1], SIGKILL);
    wait_for(pids[1]);
    if (!ended) ::kill(pids[0], SIGKILL);
    const std::string output = slurp(dir + "/" + name + "-rank0.txt");
    INFO("rank 0 after " << seconds << " s: " << output);
    REQUIRE(ended);
    REQUIRE(seconds < timeout + 5);            // the timeout, 1.5 s to name the rank, the exit
    if (sig == SIGKILL) REQUIRE(seconds < 5);  // a dead rank is noticed at once, not at the timeout
    REQUIRE((WIFEXITED(status) && WEXITSTATUS(status) != 0));
    REQUIRE(output.find("rank 1") != std::string::npos);
    REQUIRE(output.find("stopped answering") != std::string::npos);

    const std::string state = dir + "/" + name + ".pt.train";
    int64_t saved = 0;
    REQUIRE_NOTHROW(saved = ban::load_checkpoint(state).state->step);
    REQUIRE(saved >= 10);
    // Resumed on one rank with the same global batch (2 x 4).
    const pid_t resumed = spawn(with(tiny_run(dir, name, 8), {"--resume", "--max-steps", std::to_string(saved + 5)}),
                                dir + "/resume.txt");
    INFO("resume: " << slurp(dir + "/resume.txt"));
    REQUIRE(succeeded(wait_for(resumed)));
    REQUIRE(ban::load_checkpoint(state).state->step == saved + 5);
  }
}

TEST_CASE("ranks started with different options refuse to start, naming the option") {
  const std::string dir = ban::test::scratch_dir("distributed-mismatch");
  ban::test::write_small_manifest(dir);
  const int port = free_port();
  const auto base = with(tiny_run(dir, "m", 4), {"--max-steps", "3"});
  const std::vector<int> st = run_two(dir, "m", with(base, rank_flags(0, port, "30")),
                                      with(with(base, {"--hidden", "24"}), rank_flags(1, port, "30")));
  for (int r : {0, 1}) {
    const std::string output = slurp(dir + "/m-rank" + std::to_string(r) + ".txt");
    INFO("rank " << r << ": " << output);
    REQUIRE((WIFEXITED(st[static_cast<std::size_t>(r)]) && WEXITSTATUS(st[static_cast<std::size_t>(r)]) != 0));
    REQUIRE(output.find("option 'hidden_size' differs across ranks") != std::string::npos);
  }
  REQUIRE_FALSE(fs::exists(dir + "/m.pt.train"));
}
