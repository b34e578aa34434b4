// The typed choices a network is built from, without LibTorch: architecture, what the LSTM step
// is fed, what missing entries look like at the input, and the attention mode. The nn headers
// and TrainerOptions use these; each has a to_string and a parse (ArgumentError naming the
// accepted names) for command lines and model files.
#pragma once

#include "ban/export.hpp"

#include <string>

namespace ban {

enum class Architecture { ban, lstm, fcnn };

BAN_API const char* to_string(Architecture architecture) noexcept;  // "ban" | "lstm" | "fcnn"
BAN_API Architecture parse_architecture(const std::string& text);   // ArgumentError for anything else

namespace nn {

// What the attention does. `learned` is BAN. The other two exist for tests and ablations:
// `uniform` fixes alpha_t^i = 1/T; `current_frame` fixes alpha_t = one-hot(t), which makes the
// cell a plain LSTM on m_t (parity with torch::nn::LSTM).
enum class AttentionMode { learned, uniform, current_frame };

// What the LSTM step receives. The paper (eq. 1-2) feeds only the attended input m~_t
// (`attended`); `attended_and_current` also feeds the current memory entry m_t, i.e. the input
// is [m~_t; m_t] (input feeding).
enum class InputFeeding { attended, attended_and_current };

// What the network sees at missing entries: zeros (the paper) or the per-window linear fill.
enum class InputFill { zeros, linear };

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
