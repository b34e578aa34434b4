// The typed choices a network is built from, without LibTorch: architecture, what the LSTM step
// is fed, what missing entries look like at the input, and the attention mode. The nn headers
// and TrainerOptions use these; each has a to_string and a parse (ArgumentError naming the
// accepted names) for command lines and model files.
#pragma once

#include "ban/export.hpp"

#include <string>

namespace ban {

enum class Architecture {
  Ban,
  Lstm,
  Fcnn,
  // The old lowercase spellings: deprecated, kept for one release.
  ban [[deprecated("use Ban")]] = Ban,
  lstm [[deprecated("use Lstm")]] = Lstm,
  fcnn [[deprecated("use Fcnn")]] = Fcnn,
};

BAN_API const char* to_string(Architecture architecture) noexcept;  // "ban" | "lstm" | "fcnn"
BAN_API Architecture parse_architecture(const std::string& text);   // ArgumentError for anything else

namespace nn {

// What the attention does. `Learned` is BAN. The other two exist for tests and ablations:
// `Uniform` fixes alpha_t^i = 1/T; `CurrentFrame` fixes alpha_t = one-hot(t), which makes the
// cell a plain LSTM on m_t (parity with torch::nn::LSTM).
enum class AttentionMode {
  Learned,
  Uniform,
  CurrentFrame,
  // The old lowercase spellings: deprecated, kept for one release.
  learned [[deprecated("use Learned")]] = Learned,
  uniform [[deprecated("use Uniform")]] = Uniform,
  current_frame [[deprecated("use CurrentFrame")]] = CurrentFrame,
};

// What the LSTM step receives. The paper (eq. 1-2) feeds only the attended input m~_t
// (`Attended`); `AttendedAndCurrent` also feeds the current memory entry m_t, i.e. the input
// is [m~_t; m_t] (input feeding).
enum class InputFeeding {
  Attended,
  AttendedAndCurrent,
  // The old lowercase spellings: deprecated, kept for one release.
  attended [[deprecated("use Attended")]] = Attended,
  attended_and_current [[deprecated("use AttendedAndCurrent")]] = AttendedAndCurrent,
};

// What the network sees at missing entries: zeros (the paper) or the per-window linear fill.
enum class InputFill {
  Zeros,
  Linear,
  // The old lowercase spellings: deprecated, kept for one release.
  zeros [[deprecated("use Zeros")]] = Zeros,
  linear [[deprecated("use Linear")]] = Linear,
};

BAN_API const char* to_string(AttentionMode mode) noexcept;
BAN_API const char* to_string(InputFeeding feeding) noexcept;
BAN_API const char* to_string(InputFill fill) noexcept;
// Parse the names above ("learned", "uniform", "current_frame"; "attended",
// "attended_and_current"; "zeros", "linear"); throw ArgumentError otherwise.
BAN_API AttentionMode parse_attention_mode(const std::string& text);
BAN_API InputFeeding parse_input_feeding(const std::string& text);
BAN_API InputFill parse_input_fill(const std::string& text);

}  // namespace nn

}  // namespace ban
