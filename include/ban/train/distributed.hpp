// Data-parallel training over torch's c10d: a TCPStore for rendezvous and a ProcessGroupGloo
// for the collectives (docs/distributed.md).
//
// Who is who: DistributedOptions, filled from flags, else from the torchrun environment
// (WORLD_SIZE, RANK, LOCAL_RANK, MASTER_ADDR, MASTER_PORT), else from SLURM's (SLURM_NTASKS,
// SLURM_PROCID, SLURM_LOCALID; MASTER_ADDR or a one-host SLURM_JOB_NODELIST), else one process.
//
// What is shared: `DataParallel` is the trainer's view of the group. With world size 1 it opens
// no socket and every call is the single-process identity, so the trainer has one code path.
// With more ranks: options are compared through the store (a difference names the option),
// rank 0's initial weights are broadcast and checked, gradients are summed in flat buckets,
// the stop decision (time limit, signal) is agreed with the gradients, and a collective that
// fails or exceeds the timeout becomes an Error naming the rank that stopped answering.
//
// Sharded data: the training clips are dealt to `shards` shards (ban::DatasetOptions::shard_count);
// rank r of W holds shards [r S/W, (r+1) S/W). A global batch is S equal parts, part s drawn
// from shard s by a per-epoch permutation of its windows, so the batch of step t is a function
// of (seed, t, S, global batch) and not of the world size: 2 ranks with batch B and 1 rank with
// batch 2B (both S = 2) see the same windows.
#pragma once

#include "ban/export.hpp"

#include <torch/arg.h>

#include <ATen/core/Tensor.h>

#include "ban/nn/pose_prior.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ban {

class Normaliser;
struct Clip;

struct BAN_API DistributedOptions {
  TORCH_ARG(int64_t, world_size) = 0;  // 0 = from the environment (torchrun, SLURM), else 1
  TORCH_ARG(int64_t, rank) = -1;       // -1 = from the environment, else 0
  TORCH_ARG(std::string, master);      // "ADDR:PORT" of rank 0's store; empty = the environment's
  // Seconds a rendezvous or collective may wait for the other ranks before failing.
  TORCH_ARG(double, timeout_seconds) = 300;
};

// The resolved identity of this process. `source` says where it came from ("flags",
// "torchrun environment", "SLURM environment" or "single process").
struct BAN_API ProcessIdentity {
  int64_t world_size = 1, rank = 0, local_rank = 0;
  std::string host = "127.0.0.1";
  int port = 29500;
  double timeout_seconds = 300;
  std::string source = "single process";
  // Under torchrun (TORCHELASTIC_USE_AGENT_STORE=True) the launcher's agent already serves the
  // store on MASTER_PORT: every rank is then a client, under the prefix PyTorch uses.
  bool agent_store = false;
  std::string store_prefix;  // "/worker/attempt_<TORCHELASTIC_RESTART_COUNT>" with the agent store
};

// Flags win over the environment; `getenv` is injectable for tests. ArgumentError for a rank
// outside [0, world size), a bad port or timeout, or a multi-process run without a master.
BAN_API ProcessIdentity resolve_identity(const DistributedOptions& options,
                                         const char* (*getenv)(const char*) = nullptr);

// Why the ranks agreed to stop before the step limit.
enum class StopReason {
  None,
  TimeLimit,
  Signal,
  // The old lowercase spellings: deprecated, kept for one release.
  none [[deprecated("use None")]] = None,
  time_limit [[deprecated("use TimeLimit")]] = TimeLimit,
  signal [[deprecated("use Signal")]] = Signal,
};

// One step's windows: indices into the rank's training windows and each one's slot in the
// global batch (the slot seeds its mask and augmentation).
struct BAN_API BatchPlan {
  std::vector<int64_t> windows, slots;
};

// Deals a rank's windows into batches. `window_shard[i]` is window i's shard; the rank holds
// `held` (ascending) of `shards`; every shard gives `per_shard` windows per step. With one
// shard this is the single-process sampler: a permutation of all windows per epoch by
// splitmix(seed, epoch), step t taking positions [t B, (t + 1) B).
class BAN_API ShardSampler {
 public:
  ShardSampler(const std::vector<int64_t>& window_shard, std::vector<int64_t> held, int64_t per_shard,
               std::uint64_t seed);  // DataError when a held shard has no window
  BatchPlan plan(int64_t step) const;

 private:
  std::vector<std::vector<int64_t>> windows_;  // per held shard, window indices in order
  std::vector<int64_t> held_;
  int64_t per_shard_;
  std::uint64_t seed_;
};

class BAN_API DataParallel {
 public:
  // Joins the group (world size > 1): rank 0 serves the TCPStore, everyone builds the Gloo
  // group. IoError naming the master when it cannot be reached within the timeout.
  explicit DataParallel(const ProcessIdentity& identity);
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int64_t rank() const noexcept { return id_.rank; }
  int64_t world_size() const noexcept { return id_.world_size; }
  bool is_root() const noexcept { return id_.rank == 0; }
  const ProcessIdentity& identity() const noexcept { return id_; }

  // Every rank posts its `options_json` (a JSON object) and compares it with every other's;
  // ArgumentError naming the first differing key and both ranks' values.
  void check_same_options(const std::string& options_json);
  // The shards this rank holds of `shards` (a multiple of the world size, else ArgumentError).
  std::vector<int64_t> held_shards(int64_t shards) const;
  // Normaliser::fit over the union of every rank's train-split clips.
  Normaliser fit_normaliser(const std::vector<Clip>& clips);
  // nn::fit_pose_prior over the union of every rank's `frames` ([N, D] complete training frames,
  // N may be 0 on a rank): the mean from the ranks' sums, then the covariance from their sums of
  // centred outer products (two passes, as the one-process fit). ArgumentError as fit_pose_prior
  // (fewer than 2 frames on all ranks together, a non-finite frame on this rank).
  nn::PosePrior fit_pose_prior(const at::Tensor& frames);
  // Overwrites `tensors` with rank 0's; CheckpointError naming this rank when they differed.
  void broadcast_and_check(const std::vector<at::Tensor>& tensors, const std::string& what);
  // Sums a small float64 tensor over the ranks (in place); `what` names it in errors.
  void sum(at::Tensor& values, const char* what = "an allreduce");
  // This rank's share of global counts: counts / sum over ranks (0 where the sum is 0).
  std::vector<double> shares(const std::vector<double>& counts);
  // Sums the gradients of `parameters` over the ranks in flat buckets (bucket_bytes each), with
  // `loss` and this rank's stop flags riding along; returns the summed loss.
  double allreduce_gradients(const std::vector<at::Tensor>& parameters, double loss);
  // Called before each step, `done` steps done so far (what error messages count). The stop
  // decision: with one rank the flags themselves; with more, the flags any rank sent with the
  // previous step's gradients (so every rank stops after the same step).
  StopReason begin_step(int64_t done, bool time_up, bool signal);
  // Every rank's value, in rank order.
  std::vector<double> gather(double value);
  // Bytes of gradient (and flags) one rank sends into allreduce per step.
  int64_t allreduce_bytes() const noexcept { return allreduce_bytes_; }
  static constexpr int64_t bucket_bytes = 4 << 20;  // gradient bucket size (docs/distributed.md)

 private:
  struct Impl;
  ProcessIdentity id_;
  std::unique_ptr<Impl> impl_;
  StopReason pending_ = StopReason::None, agreed_ = StopReason::None;
  int64_t allreduce_bytes_ = 0, step_ = -1;  // step_: steps done before this one; -1 = start-up
};

}  // namespace ban
