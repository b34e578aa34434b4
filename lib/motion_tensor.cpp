#include "ban/motion_tensor.hpp"

#include <cmath>
#include <limits>

#include "ban/error.hpp"

namespace ban {

at::Tensor positions_tensor(const Motion& motion) {
  const auto f = static_cast<int64_t>(motion.frames());
  const auto j = static_cast<int64_t>(motion.joints());
  if (motion.positions.size() != static_cast<std::size_t>(f * j * 3)) {
    throw DataError("motion arrays do not match its skeleton", motion.source);
  }
  at::Tensor out = at::empty({f, j, 3}, at::kDouble);
  std::copy(motion.positions.begin(), motion.positions.end(), out.data_ptr<double>());
  return out;
}

at::Tensor observed_tensor(const Motion& motion) {
  const auto f = static_cast<int64_t>(motion.frames());
  const auto j = static_cast<int64_t>(motion.joints());
  at::Tensor out = at::empty({f, j}, at::kBool);
  bool* p = out.data_ptr<bool>();
  for (std::size_t i = 0; i < motion.observed.size(); ++i) p[i] = motion.observed[i] != 0;
  return out;
}

namespace {
void fill_from_tensors(Motion& m, const at::Tensor& positions, const at::Tensor& observed) {
  const auto j = static_cast<int64_t>(m.skeleton.size());
  if (positions.dim() != 3 || positions.size(2) != 3 || positions.size(1) != j) {
    std::string got = "[";
    for (int64_t d = 0; d < positions.dim(); ++d) got += (d ? ", " : "") + std::to_string(positions.size(d));
    throw ArgumentError("positions must be [frames, " + std::to_string(j) + ", 3], got " + got + "]", m.source);
  }
  if (observed.dim() != 2 || observed.size(0) != positions.size(0) || observed.size(1) != j) {
    throw ArgumentError("observed mask must be [frames, joints] matching the positions", m.source);
  }
  if (!at::isFloatingType(positions.scalar_type())) throw ArgumentError("positions must be floating point");
  const at::Tensor p = positions.to(at::kCPU, at::kDouble).contiguous();
  const at::Tensor o = observed.to(at::kCPU).ne(0).contiguous();
  const auto n = static_cast<std::size_t>(positions.size(0) * j);
  m.positions.assign(p.data_ptr<double>(), p.data_ptr<double>() + n * 3);
  m.observed.resize(n);
  const bool* ob = o.data_ptr<bool>();
  for (std::size_t i = 0; i < n; ++i) {
    m.observed[i] = ob[i] ? 1 : 0;
    if (!ob[i]) {
      for (std::size_t a = 0; a < 3; ++a) m.positions[i * 3 + a] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  m.validate();
}
}  // namespace

Motion motion_from_tensors(const Motion& like, const at::Tensor& positions, const at::Tensor& observed) {
  Motion m;
  m.skeleton = like.skeleton;
  m.fps = like.fps;
  m.unit = like.unit;
  m.file_unit_metres = like.file_unit_metres;
  m.source = like.source;
  m.first_frame = like.first_frame;
  fill_from_tensors(m, positions, observed);
  return m;
}

Motion motion_from_tensors(Skeleton skeleton, double fps, const at::Tensor& positions, const at::Tensor& observed) {
  Motion m;
  m.skeleton = std::move(skeleton);
  m.fps = fps;
  fill_from_tensors(m, positions, observed);
  return m;
}

}  // namespace ban
