#include "ban/train/distributed.hpp"

// The Gloo backend's header is guarded by the macro libtorch_cpu was built with (Torch's CMake
// config usually defines it already).
#ifndef USE_C10D_GLOO
#define USE_C10D_GLOO 1
#endif
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <fmt/core.h>
#include <torch/torch.h>

#include <algorithm>
#include <atomic>
#include <future>
#include <thread>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "ban/dataset.hpp"
#include "ban/error.hpp"
#include "ban/preprocess.hpp"

namespace ban {

using at::Tensor;
using nlohmann::json;

namespace {

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {  // the trainer's splitmix64 (lib/train/trainer.cpp)
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

const char* system_getenv(const char* name) { return std::getenv(name); }

int64_t env_integer(const char* (*getenv)(const char*), const char* name, int64_t fallback) {
  const char* text = getenv(name);
  if (!text || !*text) return fallback;
  char* end = nullptr;
  const long long v = std::strtoll(text, &end, 10);
  if (*end != '\0')
    throw ArgumentError(std::string("environment variable ") + name + "='" + text + "' is not an integer");
  return v;
}

// "ADDR:PORT" or "[IPv6]:PORT" into host and port.
void parse_master(const std::string& text, ProcessIdentity& id) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon + 1 == text.size()) {
    throw ArgumentError("--master must be ADDR:PORT, got '" + text + "'");
  }
  id.host = text.substr(0, colon);
  if (id.host.size() > 2 && id.host.front() == '[' && id.host.back() == ']')
    id.host = id.host.substr(1, id.host.size() - 2);
  const std::string port = text.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 || std::stoi(port) < 1 ||
      std::stoi(port) > 65535) {
    throw ArgumentError("--master port must be in 1..65535, got '" + port + "'");
  }
  id.port = std::stoi(port);
}

// The master from MASTER_ADDR / MASTER_PORT, or under SLURM a node list of plain host names.
std::string env_master(const char* (*getenv)(const char*)) {
  const char* addr = getenv("MASTER_ADDR");
  std::string host = addr ? addr : "";
  if (host.empty()) {
    const char* nodes = getenv("SLURM_JOB_NODELIST") ? getenv("SLURM_JOB_NODELIST") : getenv("SLURM_NODELIST");
    const std::string list = nodes ? nodes : "";
    if (!list.empty() && list.find('[') == std::string::npos) host = list.substr(0, list.find(','));
  }
  if (host.empty()) return {};
  const char* port = getenv("MASTER_PORT");
  return host + ":" + (port && *port ? port : "29500");
}

bool is_loopback(const std::string& host) { return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0; }

std::shared_ptr<::gloo::transport::Device> gloo_device(const std::string& host) {
  if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname) {
    return c10d::ProcessGroupGloo::createDeviceForInterface(ifname);
  }
  if (is_loopback(host)) return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

std::string store_text(const std::vector<uint8_t>& bytes) { return std::string(bytes.begin(), bytes.end()); }
std::vector<uint8_t> store_bytes(const std::string& text) { return std::vector<uint8_t>(text.begin(), text.end()); }

// "option 'K' differs across ranks: ..." for the first key (of either) whose values differ; "" if none.
std::string first_difference(const json& a, int64_t rank_a, const json& b, int64_t rank_b) {
  json keys = json::object();
  for (const auto& [k, v] : a.items()) keys[k] = true;
  for (const auto& [k, v] : b.items()) keys[k] = true;
  for (const auto& [key, unused] : keys.items()) {
    const json va = a.contains(key) ? a[key] : json(), vb = b.contains(key) ? b[key] : json();
    if (va != vb) {
      return "option '" + key + "' differs across ranks: rank " + std::to_string(rank_a) + " has " + va.dump() +
             ", rank " + std::to_string(rank_b) + " has " + vb.dump();
    }
  }
  return {};
}

}  // namespace

ProcessIdentity resolve_identity(const DistributedOptions& o, const char* (*getenv)(const char*)) {
  if (!getenv) getenv = system_getenv;
  ProcessIdentity id;
  id.timeout_seconds = o.timeout_seconds();
  if (!(o.timeout_seconds() > 0)) throw ArgumentError("--dist-timeout must be positive");
  std::string master = o.master();
  if (o.world_size() > 0) {
    id.world_size = o.world_size();
    id.rank = o.rank() >= 0 ? o.rank() : env_integer(getenv, "RANK", env_integer(getenv, "SLURM_PROCID", 0));
    id.source = "flags";
  } else if (getenv("WORLD_SIZE")) {
    id.world_size = env_integer(getenv, "WORLD_SIZE", 1);
    id.rank = o.rank() >= 0 ? o.rank() : env_integer(getenv, "RANK", 0);
    id.local_rank = env_integer(getenv, "LOCAL_RANK", 0);
    id.source = "torchrun environment";
    const char* agent = getenv("TORCHELASTIC_USE_AGENT_STORE");
    id.agent_store = agent && std::string(agent) == "True";
    const char* attempt = getenv("TORCHELASTIC_RESTART_COUNT");
    if (id.agent_store) id.store_prefix = std::string("/worker/attempt_") + (attempt && *attempt ? attempt : "0");
  } else if (getenv("SLURM_NTASKS") && getenv("SLURM_PROCID")) {
    id.world_size = env_integer(getenv, "SLURM_NTASKS", 1);
    id.rank = o.rank() >= 0 ? o.rank() : env_integer(getenv, "SLURM_PROCID", 0);
    id.local_rank = env_integer(getenv, "SLURM_LOCALID", 0);
    id.source = "SLURM environment";
  } else if (o.rank() > 0) {
    throw ArgumentError("--rank " + std::to_string(o.rank()) + " needs --world-size");
  }
  if (id.world_size < 1) throw ArgumentError("the world size must be at least 1");
  if (id.rank < 0 || id.rank >= id.world_size) {
    throw ArgumentError("rank " + std::to_string(id.rank) + " is not in [0, " + std::to_string(id.world_size) + ") (" +
                        id.source + ")");
  }
  if (id.world_size == 1) return id;
  if (master.empty()) master = env_master(getenv);
  if (master.empty()) {
    throw ArgumentError("a run of " + std::to_string(id.world_size) +
                        " processes needs --master ADDR:PORT or MASTER_ADDR (and MASTER_PORT)");
  }
  parse_master(master, id);
  return id;
}

ShardSampler::ShardSampler(const std::vector<int64_t>& window_shard, std::vector<int64_t> held, int64_t per_shard,
                           std::uint64_t seed)
    : windows_(held.size()), held_(std::move(held)), per_shard_(per_shard), seed_(seed) {
  if (per_shard_ < 1) throw ArgumentError("the global batch must give every shard at least one window");
  for (std::size_t i = 0; i < window_shard.size(); ++i) {
    const auto h = std::find(held_.begin(), held_.end(), window_shard[i]);
    if (h != held_.end()) windows_[static_cast<std::size_t>(h - held_.begin())].push_back(static_cast<int64_t>(i));
  }
  for (std::size_t h = 0; h < held_.size(); ++h) {
    if (windows_[h].empty()) {
      throw DataError("data shard " + std::to_string(held_[h]) +
                      " has no training window (fewer training clips than shards?)");
    }
  }
}

BatchPlan ShardSampler::plan(int64_t step) const {
  BatchPlan plan;
  for (std::size_t h = 0; h < held_.size(); ++h) {
    const std::vector<int64_t>& list = windows_[h];
    const auto N = static_cast<int64_t>(list.size());
    const std::uint64_t seed = held_[h] == 0 ? seed_ : mix(seed_, 0x5A4D0000ULL + static_cast<std::uint64_t>(held_[h]));
    int64_t epoch = -1;
    std::vector<int64_t> perm;
    for (int64_t b = 0; b < per_shard_; ++b) {
      const int64_t k = step * per_shard_ + b;
      if (k / N != epoch) {
        epoch = k / N;
        perm.resize(static_cast<std::size_t>(N));
        std::iota(perm.begin(), perm.end(), 0);
        std::mt19937_64 rng(mix(seed, static_cast<std::uint64_t>(epoch)));
        std::shuffle(perm.begin(), perm.end(), rng);
      }
      plan.windows.push_back(list[static_cast<std::size_t>(perm[static_cast<std::size_t>(k % N)])]);
      plan.slots.push_back(held_[h] * per_shard_ + b);
    }
  }
  return plan;
}

struct DataParallel::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  std::chrono::milliseconds timeout{0};
  std::shared_ptr<std::atomic<bool>> beating = std::make_shared<std::atomic<bool>>(true);
  std::thread heartbeat;
  std::future<void> heartbeat_done;

  // Waits for `work`; on failure names the ranks that stopped answering.
  void wait(const c10::intrusive_ptr<c10d::Work>& work, const char* what, int64_t rank, int64_t world, int64_t step) {
    try {
      work->wait(timeout);
    } catch (const std::exception& e) {
      throw IoError(std::string(what) + " failed on rank " + std::to_string(rank) +
                    (step < 0 ? std::string(" at start-up") : " in step " + std::to_string(step + 1)) + ": " +
                    culprits(rank, world) + " (--dist-timeout " +
                    fmt::format("{:g}", static_cast<double>(timeout.count()) / 1000.0) + " s; " + first_line(e.what()) +
                    ")");
    }
  }
  void start_heartbeat(const ProcessIdentity& id);
  c10::intrusive_ptr<c10d::Store> connect(const ProcessIdentity& id, bool first);
  std::string culprits(int64_t rank, int64_t world);
  static std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }
};

// A connection to the store (the first one of rank 0 serves it, unless torchrun's agent does).
c10::intrusive_ptr<c10d::Store> DataParallel::Impl::connect(const ProcessIdentity& id, bool first) {
  c10d::TCPStoreOptions so;
  so.port = static_cast<std::uint16_t>(id.port);
  so.isServer = first && id.rank == 0 && !id.agent_store;
  so.waitWorkers = first && !id.agent_store;
  if (so.waitWorkers) so.numWorkers = static_cast<std::size_t>(id.world_size);
  so.timeout = timeout;
  c10::intrusive_ptr<c10d::Store> store = c10::make_intrusive<c10d::TCPStore>(id.host, so);
  if (id.store_prefix.empty()) return store;
  return c10::make_intrusive<c10d::PrefixStore>(id.store_prefix, store);
}

// A thread of its own, with a store connection of its own, counts ban/alive/<rank> up every
// 250 ms for as long as the process runs (a frozen or dead rank's counter stands still).
void DataParallel::Impl::start_heartbeat(const ProcessIdentity& id) {
  c10::intrusive_ptr<c10d::Store> client = connect(id, false);
  const std::string key = "ban/alive/" + std::to_string(id.rank);
  client->add(key, 1);
  auto done = std::make_shared<std::promise<void>>();
  heartbeat_done = done->get_future();
  heartbeat = std::thread([client, key, beating = beating, done] {
    try {
      while (*beating) {
        client->add(key, 1);
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
      }
    } catch (const std::exception&) {  // the store is gone: nothing left to tell
    }
    done->set_value();
  });
}

// Reads every rank's alive counter twice, 1.5 s apart, on a thread of its own so that a frozen
// store host cannot freeze this rank as well.
std::string DataParallel::Impl::culprits(int64_t rank, int64_t world) {
  auto answer = std::make_shared<std::promise<std::string>>();
  std::future<std::string> future = answer->get_future();
  std::thread([store = store, rank, world, answer] {
    try {
      auto read = [&] {
        std::vector<int64_t> v;
        for (int64_t r = 0; r < world; ++r) v.push_back(store->add("ban/alive/" + std::to_string(r), 0));
        return v;
      };
      const std::vector<int64_t> before = read();
      std::this_thread::sleep_for(std::chrono::milliseconds(1500));
      const std::vector<int64_t> after = read();
      std::string out;
      for (int64_t r = 0; r < world; ++r) {
        if (r != rank && after[static_cast<std::size_t>(r)] == before[static_cast<std::size_t>(r)])
          out += (out.empty() ? "rank " : ", rank ") + std::to_string(r);
      }
      answer->set_value(out.empty() ? "every rank is still alive, one left the collective"
                                    : out + " stopped answering");
    } catch (const std::exception&) {
      answer->set_value("rank 0 stopped answering (its store is unreachable)");
    }
  }).detach();
  if (future.wait_for(std::chrono::seconds(3)) != std::future_status::ready)
    return "rank 0 stopped answering (its store does not reply)";
  return future.get();
}

DataParallel::DataParallel(const ProcessIdentity& identity) : id_(identity), impl_(std::make_unique<Impl>()) {
  if (id_.world_size == 1) return;
  impl_->timeout = std::chrono::milliseconds(static_cast<int64_t>(id_.timeout_seconds * 1000));
  const std::string where = id_.host + ":" + std::to_string(id_.port);
  try {
    impl_->store = impl_->connect(id_, true);
    auto options = c10d::ProcessGroupGloo::Options::create(impl_->timeout);
    options->devices.push_back(gloo_device(id_.host));
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(
        c10::make_intrusive<c10d::PrefixStore>("gloo", impl_->store), static_cast<int>(id_.rank),
        static_cast<int>(id_.world_size), options);
  } catch (const std::exception& e) {
    throw IoError("rank " + std::to_string(id_.rank) + " of " + std::to_string(id_.world_size) +
                  " could not join the group at " + where + " within " + fmt::format("{:g}", id_.timeout_seconds) +
                  " s: " + Impl::first_line(e.what()));
  }
}

// The heartbeat thread ends within 250 ms unless its store call hangs (a frozen store host):
// then it is left behind, so that leaving does not wait for the dead.
DataParallel::~DataParallel() {
  if (!impl_ || !impl_->heartbeat.joinable()) return;
  *impl_->beating = false;
  if (impl_->heartbeat_done.wait_for(std::chrono::seconds(1)) == std::future_status::ready) {
    impl_->heartbeat.join();
  } else {
    impl_->heartbeat.detach();
  }
}

void DataParallel::check_same_options(const std::string& options_json) {
  if (world_size() == 1) return;
  auto& store = *impl_->store;
  store.set("ban/options/" + std::to_string(rank()), store_bytes(options_json));
  const json mine = json::parse(options_json);
  std::string difference;
  for (int64_t r = 0; r < world_size() && difference.empty(); ++r) {
    const json theirs = json::parse(store_text(store.get("ban/options/" + std::to_string(r))));
    difference = first_difference(theirs, r, mine, rank());
  }
  // Rank 0 hosts the store: it leaves only after every rank has read what it needs.
  if (store.add("ban/options_read", 1) == world_size()) store.set("ban/options_all_read", store_bytes("1"));
  if (is_root()) store.wait({"ban/options_all_read"});
  if (!difference.empty()) throw ArgumentError(difference);
}

std::vector<int64_t> DataParallel::held_shards(int64_t shards) const {
  if (shards < world_size() || shards % world_size() != 0) {
    throw ArgumentError("--data-shards " + std::to_string(shards) + " is not a multiple of the world size " +
                        std::to_string(world_size()));
  }
  std::vector<int64_t> held;
  const int64_t per = shards / world_size();
  for (int64_t s = rank() * per; s < (rank() + 1) * per; ++s) held.push_back(s);
  return held;
}

Normaliser DataParallel::fit_normaliser(const std::vector<Clip>& clips) {
  if (world_size() == 1) return ban::fit_normaliser(clips);
  const int64_t J = clips.front().local.size(1);
  Tensor stats = torch::zeros({J, 4}, torch::kDouble);  // x, y, z sums and the count per joint
  for (const Clip& c : clips) {
    if (c.split != "train") continue;
    stats.slice(1, 0, 3) += c.local.masked_fill(c.observed.logical_not().unsqueeze(-1), 0.0).sum(0);
    stats.select(1, 3) += c.observed.sum(0).to(torch::kDouble);
  }
  sum(stats, "the normaliser fit");
  const Tensor count = stats.select(1, 3);
  if (count.sum().item<double>() == 0.0) throw DataError("normaliser fit: no observed entries on any rank");
  const Tensor mean = torch::where(count.gt(0).unsqueeze(-1), stats.slice(1, 0, 3) / count.clamp_min(1.0).unsqueeze(-1),
                                   torch::zeros({J, 3}, torch::kDouble));
  Tensor peak = torch::zeros({1}, torch::kDouble);
  for (const Clip& c : clips) {
    if (c.split != "train" || c.local.numel() == 0) continue;
    const Tensor dev = (c.local - mean).abs().masked_fill(c.observed.logical_not().unsqueeze(-1), 0.0);
    peak = torch::maximum(peak, dev.max().view({1}));
  }
  std::vector<Tensor> io{peak};
  c10d::AllreduceOptions max;
  max.reduceOp = c10d::ReduceOp::MAX;
  impl_->wait(impl_->group->allreduce(io, max), "normaliser fit", rank(), world_size(), step_);
  return Normaliser(mean, peak.item<double>());
}

nn::PosePrior DataParallel::fit_pose_prior(const Tensor& frames) {
  if (world_size() == 1) return nn::fit_pose_prior(frames);
  if (!frames.defined() || frames.dim() != 2 || frames.size(1) < 1)
    throw ArgumentError("fit_pose_prior: frames must be [N, D >= 1]");
  torch::NoGradGuard no_grad;
  const Tensor x = frames.to(torch::kFloat64);
  if (!torch::isfinite(x).all().item<bool>()) throw ArgumentError("fit_pose_prior: frames must be finite");
  const int64_t D = x.size(1);
  Tensor first = torch::cat({x.sum(0), torch::full({1}, static_cast<double>(x.size(0)), torch::kFloat64)});
  sum(first, "the pose prior's mean");
  const double n = first[D].item<double>();
  if (n < 2) throw ArgumentError("fit_pose_prior: fewer than 2 complete training frames on all ranks together");
  nn::PosePrior p;
  p.mean = first.slice(0, 0, D) / n;
  const Tensor c = x - p.mean;
  Tensor scatter = c.t().mm(c);
  sum(scatter, "the pose prior's covariance");
  p.cov = scatter / (n - 1.0);
  return p;
}

void DataParallel::broadcast_and_check(const std::vector<Tensor>& tensors, const std::string& what) {
  if (world_size() == 1) return;
  torch::NoGradGuard no_grad;
  std::vector<Tensor> flat;
  for (const Tensor& t : tensors) flat.push_back(t.detach().reshape({-1}).to(torch::kDouble));
  const Tensor mine = torch::cat(flat);
  std::vector<Tensor> io{mine.clone()};
  impl_->wait(impl_->group->broadcast(io), "broadcast", rank(), world_size(), step_);
  const double diff = (io[0] - mine).abs().max().item<double>();
  const std::vector<double> diffs = gather(diff);
  int64_t offset = 0;
  for (const Tensor& t : tensors) {
    t.detach().copy_(io[0].slice(0, offset, offset + t.numel()).view(t.sizes()).to(t.dtype()));
    offset += t.numel();
  }
  for (std::size_t r = 1; r < diffs.size(); ++r) {
    if (diffs[r] != 0) {
      throw CheckpointError("rank " + std::to_string(r) + "'s " + what + " differ from rank 0's (largest difference " +
                            std::to_string(diffs[r]) + "): do the ranks read the same files?");
    }
  }
}

void DataParallel::sum(Tensor& values, const char* what) {
  if (world_size() == 1) return;
  std::vector<Tensor> io{values};
  impl_->wait(impl_->group->allreduce(io), what, rank(), world_size(), step_);
}

std::vector<double> DataParallel::shares(const std::vector<double>& counts) {
  Tensor total = torch::tensor(counts, torch::kDouble);
  sum(total, "the loss-count allreduce");
  std::vector<double> out(counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double t = total[static_cast<int64_t>(i)].item<double>();
    out[i] = t > 0 ? counts[i] / t : 0.0;
  }
  return out;
}

std::vector<double> DataParallel::gather(double value) {
  Tensor all = torch::zeros({world_size()}, torch::kDouble);
  all[rank()] = value;
  sum(all, "a gather");
  return std::vector<double>(all.data_ptr<double>(), all.data_ptr<double>() + world_size());
}

double DataParallel::allreduce_gradients(const std::vector<Tensor>& parameters, double loss) {
  if (world_size() == 1) return loss;
  torch::NoGradGuard no_grad;
  // Buckets of consecutive parameters, each flattened into one buffer and reduced on its own.
  std::vector<std::vector<std::size_t>> members(1);
  int64_t bytes = 0, total = 0;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const int64_t b = parameters[i].numel() * static_cast<int64_t>(parameters[i].element_size());
    if (bytes > 0 && bytes + b > bucket_bytes) {
      members.emplace_back();
      bytes = 0;
    }
    members.back().push_back(i);
    bytes += b;
    total += b;
  }
  std::vector<Tensor> buffers;
  std::vector<c10::intrusive_ptr<c10d::Work>> works;
  for (const auto& bucket : members) {
    std::vector<Tensor> parts;
    for (std::size_t i : bucket) {
      const Tensor& g = parameters[i].grad();
      parts.push_back(g.defined() ? g.reshape({-1}) : torch::zeros({parameters[i].numel()}, parameters[i].options()));
    }
    buffers.push_back(torch::cat(parts));
    std::vector<Tensor> io{buffers.back()};
    works.push_back(impl_->group->allreduce(io));
  }
  Tensor extra =
      torch::tensor({loss, pending_ == StopReason::TimeLimit ? 1.0 : 0.0, pending_ == StopReason::Signal ? 1.0 : 0.0},
                    torch::kDouble);
  std::vector<Tensor> io{extra};
  works.push_back(impl_->group->allreduce(io));
  for (const auto& w : works) impl_->wait(w, "gradient allreduce", rank(), world_size(), step_);
  for (std::size_t k = 0; k < members.size(); ++k) {
    int64_t offset = 0;
    for (std::size_t i : members[k]) {
      const Tensor& p = parameters[i];
      const Tensor part = buffers[k].slice(0, offset, offset + p.numel()).view(p.sizes());
      if (p.grad().defined()) {
        p.grad().copy_(part);
      } else {
        p.mutable_grad() = part.clone();
      }
      offset += p.numel();
    }
  }
  allreduce_bytes_ = total + extra.numel() * 8;
  agreed_ = extra[2].item<double>() > 0 ? StopReason::Signal
                                        : (extra[1].item<double>() > 0 ? StopReason::TimeLimit : StopReason::None);
  return extra[0].item<double>();
}

StopReason DataParallel::begin_step(int64_t done, bool time_up, bool signal) {
  step_ = done;
  const StopReason local = time_up ? StopReason::TimeLimit : (signal ? StopReason::Signal : StopReason::None);
  if (world_size() == 1) return local;
  pending_ = local;
  return agreed_;
}

}  // namespace ban
