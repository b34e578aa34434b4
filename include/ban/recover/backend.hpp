// The network backend: how libban's torch-free core reaches a trained network.
//
// The core (ban::core: io, fill, the recovery facade, the C API) links no LibTorch. The first
// time a network is needed (ban::Recoverer, the default ensemble), network_backend() loads
// libban_torch (ban::torch), which implements this interface on LibTorch, the way inference
// runtimes load an execution provider: from $BAN_BACKEND when set, else from the folder that
// holds libban_core itself. Nothing else in the core knows about tensors.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "ban/motion.hpp"

namespace ban {

// What a model file declares.
struct BAN_API NetworkInfo {
  std::string architecture;  // "ban", or a learned baseline ("lstm", "fcnn")
  Skeleton skeleton;         // the model's joints, in its order, with its bones
  double fps = 30.0;         // the model's frame rate (clips are resampled to it)
  std::size_t window = 0;    // frames per network window
};

// One loaded model. Thread-compatible: predict() is const and may run concurrently.
class BAN_API NetworkModel {
 public:
  virtual ~NetworkModel() = default;
  virtual const NetworkInfo& info() const = 0;
  // `clip` is in the model's joint order and frame rate (F frames; some samples observed).
  // Runs the windows that start at `starts` (each info().window frames; the last may run past
  // the clip's end, padded as missing), `batch` windows per forward pass, cross-fades them and
  // returns the network's estimate of every sample: F × J × 3 values in the clip's units.
  virtual std::vector<double> predict(const Motion& clip, const std::vector<std::size_t>& starts, int batch) const = 0;
};

class BAN_API NetworkBackend {
 public:
  virtual ~NetworkBackend() = default;
  // Loads a libban model file (IoError / CheckpointError when it cannot).
  virtual std::unique_ptr<NetworkModel> load(const std::string& path) const = 0;
};

// Interface version: libban_torch exports `ban_network_backend_v1`, returning its backend.
inline constexpr int kNetworkBackendVersion = 1;

// The backend, loaded on the first call (thread-safe; never unloaded). Throws IoError naming
// the path tried and the loader's message when libban_torch cannot be loaded.
BAN_API const NetworkBackend& network_backend();
// Where network_backend() loads libban_torch from ($BAN_BACKEND, else next to libban_core).
BAN_API std::string network_backend_path();
// True once the backend is loaded in this process (for tests and `ban doctor`).
BAN_API bool network_backend_loaded() noexcept;

}  // namespace ban
