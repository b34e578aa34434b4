// Crash safety of training: `ban train` is killed with SIGKILL again and again, at random
// moments and while a checkpoint file is being written. After every kill the resumable state
// (MODEL.pt.train) and the best model (MODEL.pt) must load, the JSONL log must hold only whole
// records, and `--resume` must continue from the step saved in MODEL.pt.train. A kill "while
// writing" is made certain by freezing the trainer (SIGSTOP) as soon as the temp file of the
// atomic write appears: if the temp file is still there once it is frozen, the write has not
// been renamed into place yet, and the previous checkpoint is checked while the trainer is
// frozen mid-write (several times per write, to step through it). Then it is killed.
// (REQUIRE only: <torch/torch.h> brings glog, whose CHECK macro replaces Catch's.)
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ban/error.hpp"
#include "ban/train/checkpoint.hpp"
#include "support/process.hpp"
#include "support/test_data.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

using ban::test::slurp;
using ban::test::spawn;
using ban::test::wait_for;

bool exited(pid_t pid, int& status) {
  const pid_t r = ::waitpid(pid, &status, WNOHANG);
  if (r < 0) FAIL("waitpid: " << std::strerror(errno));
  return r == pid;
}

std::vector<std::string> temp_files(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp") != std::string::npos) out.push_back(e.path().filename().string());
  }
  return out;
}

// Log records appended since byte `from`; every line must be a whole JSON object.
std::vector<json> log_records(const std::string& path, std::size_t from) {
  const std::string text = slurp(path);
  std::vector<json> out;
  if (from >= text.size()) return out;
  REQUIRE((from == 0 || text[from - 1] == '\n'));
  std::stringstream ss(text.substr(from));
  for (std::string line; std::getline(ss, line);) {
    INFO("log line: " << line);
    REQUIRE_NOTHROW(out.push_back(json::parse(line)));
  }
  REQUIRE(text.back() == '\n');  // no torn last line
  return out;
}

std::size_t file_size_or_zero(const std::string& path) {
  std::error_code ec;
  const auto n = fs::file_size(path, ec);
  return ec ? 0 : static_cast<std::size_t>(n);
}

}  // namespace

TEST_CASE("ban train survives SIGKILL at any moment, also mid-checkpoint, and --resume continues") {
  const std::string dir = ban::test::scratch_dir("train_sigkill");
  ban::test::write_small_manifest(dir);
  const std::string model = dir + "/m.pt", state = model + ".train", log = dir + "/log.jsonl";
  const std::vector<std::string> base{"train", "--data",      dir,  "--out",    model, "--preset",
                                      "tiny",  "--window",    "16", "--stride", "8",   "--batch",
                                      "4",     "--val-every", "3",  "--seed",   "5",   "--checkpoint-seconds",
                                      "0",     "--log",       log};

  enum class Kill { WhileWritingState, WhileWritingBest, AtRandom };
  const std::vector<Kill> plan{Kill::AtRandom,          Kill::WhileWritingState, Kill::AtRandom,
                               Kill::WhileWritingBest,  Kill::WhileWritingState, Kill::AtRandom,
                               Kill::WhileWritingState, Kill::AtRandom,          Kill::WhileWritingBest};
  std::mt19937 rng(20261214);
  std::uniform_int_distribution<int> delay_ms(50, 4000);     // start-up (data, model) takes ~1 s of it
  std::uniform_int_distribution<int> warm_up_ms(500, 3000);  // before catching a write: let it train a few steps
  std::uniform_int_distribution<int> step_us(0, 2000);       // between freezes
  int64_t saved_step = -1;  // step in MODEL.pt.train after the last kill (-1: none yet)
  int frozen_mid_write = 0, mid_write_checks = 0, resumed_runs = 0, stale_temp_max = 0;

  for (std::size_t round = 0; round < plan.size(); ++round) {
    const bool resume = fs::exists(state);
    const int64_t start_step = resume ? saved_step : 0;
    std::vector<std::string> args = base;
    args.push_back("--max-steps");
    args.push_back("1000000");
    if (resume) args.push_back("--resume");
    const std::size_t log_from = file_size_or_zero(log);
    const std::string output = dir + "/out-" + std::to_string(round) + ".txt";
    const pid_t pid = spawn(args, output);
    INFO("round " << round << ", pid " << pid << (resume ? ", --resume from step " + std::to_string(saved_step) : ""));
    int status = 0;
    bool gone = false;

    if (plan[round] == Kill::AtRandom) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(delay_ms(rng));
      while (std::chrono::steady_clock::now() < until && !(gone = exited(pid, status)))
        std::this_thread::sleep_for(1ms);
    } else {
      const std::string target = plan[round] == Kill::WhileWritingState ? state : model;
      const std::string temp = target + ".tmp-" + std::to_string(pid);
      const auto warm_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(warm_up_ms(rng));
      while (std::chrono::steady_clock::now() < warm_up && !(gone = exited(pid, status)))
        std::this_thread::sleep_for(1ms);
      const auto give_up = std::chrono::steady_clock::now() + 20s;
      // Freeze it several times while the temp file exists (stepping through the write: open,
      // write, fsync, rename), check the file being replaced each time, kill at the last freeze.
      int freezes = 0;
      while (!(gone = exited(pid, status)) && std::chrono::steady_clock::now() < give_up) {
        if (!fs::exists(temp)) {
          std::this_thread::sleep_for(100us);
          continue;
        }
        REQUIRE(::kill(pid, SIGSTOP) == 0);
        int st = 0;  // wait until it is really stopped
        while (::waitpid(pid, &st, WUNTRACED) < 0) REQUIRE(errno == EINTR);
        if (!WIFSTOPPED(st)) {  // it ended between the poll and the signal
          status = st;
          gone = true;
          break;
        }
        if (fs::exists(temp)) {  // caught before the rename
          if (freezes++ == 0) ++frozen_mid_write;
          ++mid_write_checks;
          // The file being replaced is whole while its successor is half written.
          if (fs::exists(target)) REQUIRE_NOTHROW(ban::load_checkpoint(target));
          if (freezes == 4) break;  // killed below, while frozen
        }
        REQUIRE(::kill(pid, SIGCONT) == 0);
        std::this_thread::sleep_for(std::chrono::microseconds(step_us(rng)));
      }
    }
    if (!gone) {
      REQUIRE(::kill(pid, SIGKILL) == 0);
      status = wait_for(pid);
    }
    INFO("output: " << slurp(output));
    REQUIRE(WIFSIGNALED(status));  // exiting by itself (an error) would be a failure
    REQUIRE(WTERMSIG(status) == SIGKILL);

    // What a crash leaves behind must load.
    if (fs::exists(state)) {
      ban::LoadedModel loaded;
      REQUIRE_NOTHROW(loaded = ban::load_checkpoint(state));
      REQUIRE(loaded.state.has_value());
      REQUIRE(loaded.state->step >= std::max<int64_t>(saved_step, 0));  // never goes back
      saved_step = loaded.state->step;
    } else {
      REQUIRE(saved_step == -1);  // once written, the state file never disappears
    }
    if (fs::exists(model)) {
      ban::LoadedModel best;
      REQUIRE_NOTHROW(best = ban::load_checkpoint(model));
      REQUIRE(!best.state.has_value());
    }
    // The log holds whole records; a resumed run starts where the state file said.
    if (fs::exists(log)) {
      const std::vector<json> records = log_records(log, log_from);
      if (!records.empty()) {
        REQUIRE(records.front()["type"] == (resume ? "resume" : "baseline"));
        REQUIRE(records.front()["step"] == start_step);
        if (resume) ++resumed_runs;
      }
    }
    stale_temp_max = std::max(stale_temp_max, static_cast<int>(temp_files(dir).size()));
  }
  INFO(frozen_mid_write << " kills while a checkpoint was half written; " << resumed_runs << " resumed runs logged");
  REQUIRE(frozen_mid_write >= 3);  // each WhileWriting round retries until it catches a write
  REQUIRE(saved_step > 0);

  // Without a state file, --resume is refused with a clear message.
  {
    std::vector<std::string> args = base;
    args[4] = dir + "/absent.pt";
    args.push_back("--resume");
    const pid_t pid = spawn(args, dir + "/out-absent.txt");
    const int status = wait_for(pid);
    REQUIRE(WIFEXITED(status));
    REQUIRE(WEXITSTATUS(status) != 0);
    REQUIRE_THAT(slurp(dir + "/out-absent.txt"), Catch::Contains("no checkpoint"));
  }

  // A last resumed run to the end: it continues from the saved step, despite stale temp files.
  const int64_t final_step = saved_step + 5;
  std::vector<std::string> args = base;
  args.insert(args.end(), {"--max-steps", std::to_string(final_step), "--resume"});
  const std::size_t log_from = file_size_or_zero(log);
  const pid_t pid = spawn(args, dir + "/out-final.txt");
  const int status = wait_for(pid);
  const std::string output = slurp(dir + "/out-final.txt");
  INFO("final output: " << output);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  REQUIRE_THAT(output, Catch::Contains("stopped at step " + std::to_string(final_step)));
  const std::vector<json> records = log_records(log, log_from);
  REQUIRE(records.size() >= 2);
  REQUIRE(records.front()["type"] == "resume");
  REQUIRE(records.front()["step"] == saved_step);
  for (const json& r : records)
    if (r["type"] == "step") REQUIRE(r["step"].get<int64_t>() > saved_step);
  REQUIRE(records.back()["type"] == "end");
  REQUIRE(records.back()["step"] == final_step);
  const ban::LoadedModel final_state = ban::load_checkpoint(state);
  REQUIRE(final_state.state->step == final_step);
  REQUIRE_NOTHROW(ban::load_checkpoint(model));
  for (const std::string& t : temp_files(dir)) {
    INFO("temp file " << t);
    REQUIRE(t.find("tmp-" + std::to_string(pid)) == std::string::npos);  // a clean run leaves none
    // The final run wrote the state file, which removes the state temp files of killed writers.
    REQUIRE(t.find(".train.tmp-") == std::string::npos);
  }
  WARN(plan.size() << " kills, " << frozen_mid_write << " of them while a checkpoint was half written ("
                   << mid_write_checks << " freezes mid-write, the old file checked at each), " << resumed_runs
                   << " resumed runs logged; resumed to step " << saved_step << " and trained to " << final_step
                   << "; stale temp files left by killed writers (never read): up to " << stale_temp_max);
}
