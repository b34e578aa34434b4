#include "ban/masking_tensor.hpp"

#include <cstring>
#include <string>

#include "ban/error.hpp"

namespace ban {

at::Tensor to_tensor(const Mask& mask) {
  at::Tensor t = at::empty({static_cast<int64_t>(mask.frames), static_cast<int64_t>(mask.joints)}, at::kBool);
  bool* out = t.data_ptr<bool>();
  for (std::size_t i = 0; i < mask.keep.size(); ++i) out[i] = mask.keep[i] != 0;
  return t;
}

Mask mask_from_tensor(const at::Tensor& mask) {
  if (!mask.defined() || mask.dim() != 2) {
    throw ArgumentError(
        "mask must be a [frames, joints] tensor, got " +
        (mask.defined() ? std::to_string(mask.dim()) + " dimensions" : std::string("an undefined tensor")));
  }
  const at::Tensor keep = mask.to(at::kCPU).ne(0).contiguous();
  Mask m;
  m.frames = static_cast<std::size_t>(keep.size(0));
  m.joints = static_cast<std::size_t>(keep.size(1));
  m.keep.resize(m.frames * m.joints);
  const bool* k = keep.data_ptr<bool>();
  for (std::size_t i = 0; i < m.keep.size(); ++i) m.keep[i] = k[i] ? 1 : 0;
  return m;
}

Motion apply_mask(const Motion& motion, const at::Tensor& mask) { return apply_mask(motion, mask_from_tensor(mask)); }

}  // namespace ban
