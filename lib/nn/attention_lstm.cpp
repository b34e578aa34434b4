#include "ban/nn/attention_lstm.hpp"

#include <torch/autograd.h>
#include <torch/nn/init.h>

#include <ATen/Dispatch.h>
#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <string>
#include <vector>

#include "ban/error.hpp"

namespace ban::nn {

using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

const char* to_string(AttentionMode mode) noexcept {
  switch (mode) {
    case AttentionMode::Learned:
      return "learned";
    case AttentionMode::Uniform:
      return "uniform";
    case AttentionMode::CurrentFrame:
      return "current_frame";
  }
  return "?";
}

const char* to_string(InputFeeding feeding) noexcept {
  switch (feeding) {
    case InputFeeding::Attended:
      return "attended";
    case InputFeeding::AttendedAndCurrent:
      return "attended_and_current";
  }
  return "?";
}

AttentionMode parse_attention_mode(const std::string& text) {
  for (auto m : {AttentionMode::Learned, AttentionMode::Uniform, AttentionMode::CurrentFrame})
    if (text == to_string(m)) return m;
  throw ArgumentError("unknown attention mode '" + text + "' (learned, uniform, current_frame)");
}

InputFeeding parse_input_feeding(const std::string& text) {
  for (auto f : {InputFeeding::Attended, InputFeeding::AttendedAndCurrent})
    if (text == to_string(f)) return f;
  throw ArgumentError("unknown input feeding '" + text + "' (attended, attended_and_current)");
}

namespace {

void check_options(const AttentionLSTMOptions& o) {
  if (o.input_size() <= 0 || o.hidden_size() <= 0 || o.attention_size() <= 0)
    throw ArgumentError("attention LSTM sizes must be positive (input " + std::to_string(o.input_size()) + ", hidden " +
                        std::to_string(o.hidden_size()) + ", attention " + std::to_string(o.attention_size()) + ")");
}

void check_memory(const Tensor& memory, const AttentionLSTMOptions& o) {
  if (!memory.defined() || memory.dim() != 3)
    throw ArgumentError("attention LSTM expects memory [batch, frames, features]");
  if (memory.size(2) != o.input_size())
    throw ArgumentError("attention LSTM expects " + std::to_string(o.input_size()) + " features, got " +
                        std::to_string(memory.size(2)));
  if (memory.size(0) == 0 || memory.size(1) == 0) throw ArgumentError("attention LSTM got an empty batch or sequence");
}

// ---- the fused recurrence ------------------------------------------------------------------
// Both directions are stacked on a leading dimension of 2; "step" k processes frame k for the
// forward direction and frame T-1-k for the backward one. The attention looks at all frames,
// so only `current` (arranged in step order by the caller) and the outputs depend on the
// direction. Inputs (D = 2 directions, G = 4H gates, M = memory width, 0 without attention):
//   memory     [B, T, M]     the sequence attended over (shared by both directions)
//   keys2      [D, B, T, A]  2 U m_i
//   current    [S, D, B, G]  per-step gate inputs (bias, W_cur m_t, pinned attention terms)
//   w_rows_t   [D, M + H, G] [W_ih; W_hh]^T: gates = [m~_t, h_{t-1}] @ w_rows_t + current
//   w_query2_t [D, 2H, A]    2 W^T on [h_{t-1}; c_{t-1}]
//   v2         [D, A]        2 v
// Scores use tanh(x) = 2 sigmoid(2x) - 1: v . tanh(x) and (2v) . sigmoid(2x) differ by the
// constant sum(v), which the softmax cancels. And sigmoid(k + q) = 1 / (1 + e^-k e^-q), so with
// e^-k computed once per sequence the per-step [B, T, A] work has no transcendental function
// (LibTorch's CPU sigmoid/tanh cost 1.3 / 4.5 ns per element here, ~0.35 / 1.2 ms per step).
// Rows whose |k| or |q| exceed kExpLimit use the exact formula instead, so e^-k e^-q never
// overflows into inf * 0.

#if defined(__GNUC__) && defined(__x86_64__)
#define BAN_ALWAYS_INLINE inline __attribute__((always_inline))
#define BAN_HAVE_AVX2_CLONE 1
#else
#define BAN_ALWAYS_INLINE inline
#define BAN_HAVE_AVX2_CLONE 0
#endif

template <typename scalar_t>
constexpr scalar_t kExpLimit = std::is_same<scalar_t, float>::value ? scalar_t(80) : scalar_t(700);

// Dot product with 8 independent accumulators (vectorises without -ffast-math).
template <typename scalar_t>
BAN_ALWAYS_INLINE scalar_t dot(const scalar_t* a, const scalar_t* b, int64_t n) {
  scalar_t acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int64_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) acc[j] += a[i + j] * b[i + j];
  scalar_t total = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  for (; i < n; ++i) total += a[i] * b[i];
  return total;
}

// sig[a] = sigmoid(k[a] + q[a]) for one memory entry, fast (tables) or exact.
template <typename scalar_t>
BAN_ALWAYS_INLINE void scores_row(const scalar_t* ek, const scalar_t* eq, const scalar_t* k, const scalar_t* q,
                                  bool exact, scalar_t* sig, int64_t A) {
  if (!exact) {
    for (int64_t a = 0; a < A; ++a) sig[a] = scalar_t(1) / (scalar_t(1) + ek[a] * eq[a]);
  } else {
    for (int64_t a = 0; a < A; ++a) sig[a] = scalar_t(1) / (scalar_t(1) + std::exp(-(k[a] + q[a])));
  }
}

template <typename scalar_t>
struct AttendArgs {
  const scalar_t *ek, *keys2, *eq, *q2, *v2, *memory;
  const bool* exact_keys;  // [D * B]
  scalar_t* alpha;         // [D, B, T]
  scalar_t* row;           // the step's row buffer; m~ goes to the first M entries
  int64_t D, B, T, A, M, row_stride;
};

// Per (direction, batch row): alpha = softmax_i(sig_i . v2), m~ = sum_i alpha_i m_i.
template <typename scalar_t>
BAN_ALWAYS_INLINE void attend_rows(const AttendArgs<scalar_t>& p, int64_t begin, int64_t end) {
  std::vector<scalar_t> sig(static_cast<size_t>(p.A));
  const int64_t T = p.T, A = p.A, M = p.M;
  for (int64_t db = begin; db < end; ++db) {
    const int64_t d = db / p.B, b = db % p.B;
    const scalar_t* eq = p.eq + db * A;
    const scalar_t* q = p.q2 + db * A;
    bool exact = p.exact_keys[db];
    for (int64_t a = 0; a < A && !exact; ++a) exact = !(std::abs(q[a]) <= kExpLimit<scalar_t>);
    const scalar_t* v = p.v2 + d * A;
    scalar_t* al = p.alpha + db * T;
    scalar_t top = -std::numeric_limits<scalar_t>::infinity();
    for (int64_t i = 0; i < T; ++i) {
      const int64_t off = (db * T + i) * A;
      scores_row(p.ek + off, eq, p.keys2 + off, q, exact, sig.data(), A);
      al[i] = dot(sig.data(), v, A);
      top = std::max(top, al[i]);
    }
    scalar_t total = 0;
    for (int64_t i = 0; i < T; ++i) {
      al[i] = std::exp(al[i] - top);
      total += al[i];
    }
    const scalar_t inv = scalar_t(1) / total;
    for (int64_t i = 0; i < T; ++i) al[i] *= inv;
    scalar_t* out = p.row + db * p.row_stride;
    for (int64_t j = 0; j < M; ++j) out[j] = 0;
    for (int64_t i = 0; i < T; ++i) {
      const scalar_t w = al[i];
      const scalar_t* m = p.memory + (b * T + i) * M;
      for (int64_t j = 0; j < M; ++j) out[j] += w * m[j];
    }
  }
}

template <typename scalar_t>
struct AttendBackwardArgs {
  const scalar_t *d_att, *ek, *keys2, *eq, *q2, *v2, *memory, *alpha;
  const bool* exact_keys;
  scalar_t *d_memory, *d_keys2, *d_q2, *d_v2_partial;
  int64_t d_att_stride, D, B, T, A, M;
};

// Backward of attend_rows and of sig = sigmoid(keys2 + q2) for one step, per batch row b (both
// directions in one task, so d_memory[b] has a single writer):
//   d alpha_i = d m~ . m_i;  d e = alpha (d alpha - sum alpha d alpha);  d memory_i += alpha_i d m~;
//   d pre = d e_i v2 sig (1 - sig);  d keys2 += d pre;  d q2 = sum_i d pre;  d v2 += sum_i d e_i sig_i.
template <typename scalar_t>
BAN_ALWAYS_INLINE void attend_backward_rows(const AttendBackwardArgs<scalar_t>& p, int64_t begin, int64_t end) {
  const int64_t T = p.T, A = p.A, M = p.M;
  std::vector<scalar_t> de(static_cast<size_t>(T)), sig(static_cast<size_t>(A));
  for (int64_t b = begin; b < end; ++b) {
    for (int64_t d = 0; d < p.D; ++d) {
      const int64_t db = d * p.B + b;
      const scalar_t* dm = p.d_att + db * p.d_att_stride;
      const scalar_t* al = p.alpha + db * T;
      scalar_t weighted = 0;
      for (int64_t i = 0; i < T; ++i) {
        const scalar_t* m = p.memory + (b * T + i) * M;
        scalar_t* dmem = p.d_memory + (b * T + i) * M;
        const scalar_t w = al[i];
        const scalar_t g = dot(dm, m, M);
        for (int64_t j = 0; j < M; ++j) dmem[j] += w * dm[j];
        de[static_cast<size_t>(i)] = g;
        weighted += w * g;
      }
      for (int64_t i = 0; i < T; ++i) de[static_cast<size_t>(i)] = al[i] * (de[static_cast<size_t>(i)] - weighted);
      const scalar_t* eq = p.eq + db * A;
      const scalar_t* q = p.q2 + db * A;
      bool exact = p.exact_keys[db];
      for (int64_t a = 0; a < A && !exact; ++a) exact = !(std::abs(q[a]) <= kExpLimit<scalar_t>);
      const scalar_t* v = p.v2 + d * A;
      scalar_t* dq = p.d_q2 + db * A;
      scalar_t* dv = p.d_v2_partial + db * A;
      for (int64_t a = 0; a < A; ++a) dq[a] = 0;
      for (int64_t i = 0; i < T; ++i) {
        const int64_t off = (db * T + i) * A;
        scores_row(p.ek + off, eq, p.keys2 + off, q, exact, sig.data(), A);
        const scalar_t e = de[static_cast<size_t>(i)];
        scalar_t* dk = p.d_keys2 + off;
        for (int64_t a = 0; a < A; ++a) {
          const scalar_t s = sig[a];
          const scalar_t pre = e * v[a] * s * (scalar_t(1) - s);
          dk[a] += pre;
          dq[a] += pre;
          dv[a] += e * s;
        }
      }
    }
  }
}

#if BAN_HAVE_AVX2_CLONE
template <typename scalar_t>
__attribute__((target("avx2,fma"))) void attend_rows_avx2(const AttendArgs<scalar_t>& p, int64_t b, int64_t e) {
  attend_rows(p, b, e);
}
template <typename scalar_t>
__attribute__((target("avx2,fma"))) void attend_backward_rows_avx2(const AttendBackwardArgs<scalar_t>& p, int64_t b,
                                                                   int64_t e) {
  attend_backward_rows(p, b, e);
}
bool has_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}
#endif

template <typename scalar_t>
void attend(const AttendArgs<scalar_t>& p) {
  at::parallel_for(0, p.D * p.B, 8, [&](int64_t begin, int64_t end) {
#if BAN_HAVE_AVX2_CLONE
    if (has_avx2()) return attend_rows_avx2(p, begin, end);
#endif
    attend_rows(p, begin, end);
  });
}

template <typename scalar_t>
void attend_backward(const AttendBackwardArgs<scalar_t>& p) {
  at::parallel_for(0, p.B, 4, [&](int64_t begin, int64_t end) {
#if BAN_HAVE_AVX2_CLONE
    if (has_avx2()) return attend_backward_rows_avx2(p, begin, end);
#endif
    attend_backward_rows(p, begin, end);
  });
}

// LSTM cell backward for one step, elementwise over [D * B, H] (one kernel instead of ~17 ops):
//   dh = dh_carry + dh_out;  dc += dh o (1 - tanh(c)^2);
//   da_o = dh tanh(c) o (1 - o);  da_i = dc g i (1 - i);  da_f = dc c_prev f (1 - f);
//   da_g = dc i (1 - g^2);  dc_carry = dc f.
template <typename scalar_t>
void lstm_pointwise_backward(const scalar_t* gates, const scalar_t* tanh_c, const scalar_t* c_prev,
                             int64_t c_prev_stride, const scalar_t* dh_out, const scalar_t* dh_carry, scalar_t* dc,
                             scalar_t* d_gates, int64_t rows, int64_t H) {
  const int64_t G = 4 * H;
  for (int64_t r = 0; r < rows; ++r) {
    const scalar_t* g = gates + r * G;
    const scalar_t* cp = c_prev + r * c_prev_stride;
    scalar_t* dg = d_gates + r * G;
    for (int64_t j = 0; j < H; ++j) {
      const int64_t e = r * H + j;
      const scalar_t i = g[j], f = g[H + j], gg = g[2 * H + j], o = g[3 * H + j], tc = tanh_c[e];
      const scalar_t dh = dh_carry[e] + dh_out[e];
      const scalar_t dct = dc[e] + dh * o * (scalar_t(1) - tc * tc);
      dg[j] = dct * gg * i * (scalar_t(1) - i);
      dg[H + j] = dct * cp[j] * f * (scalar_t(1) - f);
      dg[2 * H + j] = dct * i * (scalar_t(1) - gg * gg);
      dg[3 * H + j] = dh * tc * o * (scalar_t(1) - o);
      dc[e] = dct * f;
    }
  }
}

// Without keep_steps (inference) gates, tanh_c, q2 and eq hold one step ([1, ...]), overwritten
// by the next: only the backward pass reads them later, and at 4H gates per direction they were
// most of the memory of a batch (about 4 MB per 128-frame window, all of it page-faulted in).
struct Recurrence {
  Tensor rows;    // [S+1, D, B, M + 2H]  row k = [m~_k, h_{k-1}, c_{k-1}]
  Tensor gates;   // [S or 1, D, B, G]    activated i, f, g, o
  Tensor tanh_c;  // [S or 1, D, B, H]    tanh(c_k), reused by the backward pass
  Tensor q2;      // [S or 1, D, B, A]    2 W [h_{k-1}; c_{k-1}]
  Tensor eq;      // [S or 1, D, B, A]    exp(-q2)
  Tensor ek;      // [D, B, T, A]         exp(-keys2)
  Tensor exact;   // [D, B] bool          rows with |keys2| > kExpLimit
  Tensor alpha;   // [S, D, B, T]
};

Recurrence run_recurrence(const Tensor& memory, const Tensor& keys2, const Tensor& current, const Tensor& w_rows_t,
                          const Tensor& w_query2_t, const Tensor& v2, bool learned, bool keep_steps) {
  const int64_t S = current.size(0), D = current.size(1), B = current.size(2), G = current.size(3);
  const int64_t kept = keep_steps ? S : 1;
  const int64_t H = G / 4;
  const int64_t M = learned ? memory.size(2) : 0;
  const int64_t T = learned ? memory.size(1) : 0, A = learned ? keys2.size(3) : 0;
  const int64_t W = M + 2 * H;
  const auto opts = current.options();
  Recurrence r;
  r.rows = torch::zeros({S + 1, D, B, W}, opts);
  r.gates = torch::empty({kept, D, B, G}, opts);
  r.tanh_c = torch::empty({kept, D, B, H}, opts);
  if (learned) {
    r.alpha = torch::empty({S, D, B, T}, opts);
    r.q2 = torch::empty({kept, D, B, A}, opts);
    r.eq = torch::empty({kept, D, B, A}, opts);
    r.ek = torch::exp(-keys2);
    const double limit = opts.dtype() == torch::kFloat ? kExpLimit<float> : kExpLimit<double>;
    r.exact = keys2.abs().amax({2, 3}).gt(limit).contiguous();
  }
  for (int64_t k = 0; k < S; ++k) {
    const Tensor row = r.rows[k];
    const int64_t slot = keep_steps ? k : 0;
    Tensor g = r.gates[slot];
    if (learned) {
      Tensor q = r.q2[slot], eq = r.eq[slot];
      at::bmm_out(q, row.narrow(2, M, 2 * H), w_query2_t);
      at::neg_out(eq, q).exp_();
      Tensor alpha = r.alpha[k];
      AT_DISPATCH_FLOATING_TYPES(opts.dtype().toScalarType(), "ban_attend", [&] {
        AttendArgs<scalar_t> p{r.ek.data_ptr<scalar_t>(),
                               keys2.data_ptr<scalar_t>(),
                               eq.data_ptr<scalar_t>(),
                               q.data_ptr<scalar_t>(),
                               v2.data_ptr<scalar_t>(),
                               memory.data_ptr<scalar_t>(),
                               r.exact.data_ptr<bool>(),
                               alpha.data_ptr<scalar_t>(),
                               row.data_ptr<scalar_t>(),
                               D,
                               B,
                               T,
                               A,
                               M,
                               W};
        attend(p);
      });
    }
    at::baddbmm_out(g, current[k], row.narrow(2, 0, M + H), w_rows_t);
    g.narrow(2, 0, 2 * H).sigmoid_();
    g.narrow(2, 2 * H, H).tanh_();
    g.narrow(2, 3 * H, H).sigmoid_();
    const Tensor next = r.rows[k + 1];
    const Tensor c = row.narrow(2, M + H, H);
    Tensor h_new = next.narrow(2, M, H), c_new = next.narrow(2, M + H, H);
    at::mul_out(c_new, g.narrow(2, H, H), c);
    c_new.addcmul_(g.narrow(2, 0, H), g.narrow(2, 2 * H, H));
    Tensor tc = r.tanh_c[slot];
    at::tanh_out(tc, c_new);
    at::mul_out(h_new, tc, g.narrow(2, 3 * H, H));
  }
  return r;
}

class FusedAttentionLSTM : public torch::autograd::Function<FusedAttentionLSTM> {
 public:
  // Returns {h per step [S, D, B, H], alpha per step [S, D, B, T] (empty without attention)}.
  static variable_list forward(AutogradContext* ctx, Tensor memory, Tensor keys2, Tensor current, Tensor w_rows_t,
                               Tensor w_query2_t, Tensor v2, bool learned) {
    Recurrence r = run_recurrence(memory, keys2, current, w_rows_t, w_query2_t, v2, learned, /*keep_steps=*/true);
    const int64_t H = w_rows_t.size(2) / 4;
    const int64_t M = learned ? memory.size(2) : 0;
    Tensor h_steps = r.rows.slice(0, 1).narrow(3, M, H).contiguous();
    ctx->saved_data["learned"] = learned;
    const Tensor none = torch::empty({0}, h_steps.options());
    ctx->save_for_backward({memory, keys2, w_rows_t, w_query2_t, v2, r.rows, r.gates, learned ? r.alpha : none,
                            learned ? r.q2 : none, learned ? r.eq : none, learned ? r.ek : none,
                            learned ? r.exact : none, r.tanh_c});
    Tensor alpha = learned ? r.alpha.clone() : none;
    ctx->mark_non_differentiable({alpha});
    return {h_steps, alpha};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_outputs) {
    const bool learned = ctx->saved_data["learned"].toBool();
    const auto saved = ctx->get_saved_variables();
    const Tensor &memory = saved[0], &keys2 = saved[1], &w_rows_t = saved[2], &w_query2_t = saved[3], &v2 = saved[4];
    const Tensor &rows = saved[5], &gates = saved[6], &alpha_all = saved[7], &q2_all = saved[8], &eq_all = saved[9],
                 &ek = saved[10], &exact = saved[11], &tanh_c = saved[12];
    const Tensor d_h_steps = grad_outputs[0].contiguous();
    const int64_t S = gates.size(0), D = gates.size(1), B = gates.size(2), G = gates.size(3), H = G / 4;
    const int64_t M = learned ? memory.size(2) : 0;
    const int64_t T = learned ? memory.size(1) : 0, A = learned ? keys2.size(3) : 0;
    const auto opts = gates.options();

    Tensor d_gates = torch::empty_like(gates);
    Tensor dh = torch::zeros({D, B, H}, opts), dc = torch::zeros({D, B, H}, opts);
    Tensor d_rows = torch::empty({D, B, M + H}, opts);
    const Tensor w_rows = w_rows_t.transpose(1, 2);  // [D, G, M + H]
    Tensor d_memory, d_keys2, d_q2, d_v2_partial, w_query2, dhc;
    if (learned) {
      d_memory = torch::zeros_like(memory);
      d_keys2 = torch::zeros_like(keys2);
      d_q2 = torch::empty({S, D, B, A}, opts);
      d_v2_partial = torch::zeros({D, B, A}, opts);
      w_query2 = w_query2_t.transpose(1, 2);  // [D, A, 2H]
      dhc = torch::empty({D, B, 2 * H}, opts);
    }

    for (int64_t k = S - 1; k >= 0; --k) {
      Tensor dg = d_gates[k];
      AT_DISPATCH_FLOATING_TYPES(opts.dtype().toScalarType(), "ban_lstm_backward", [&] {
        lstm_pointwise_backward<scalar_t>(gates[k].data_ptr<scalar_t>(), tanh_c[k].data_ptr<scalar_t>(),
                                          rows[k].data_ptr<scalar_t>() + M + H, M + 2 * H,
                                          d_h_steps[k].data_ptr<scalar_t>(), dh.data_ptr<scalar_t>(),
                                          dc.data_ptr<scalar_t>(), dg.data_ptr<scalar_t>(), D * B, H);
      });
      at::bmm_out(d_rows, dg, w_rows);
      dh.copy_(d_rows.narrow(2, M, H));
      if (learned) {
        Tensor dq = d_q2[k];
        const Tensor eq = eq_all[k], q = q2_all[k], alpha = alpha_all[k];
        AT_DISPATCH_FLOATING_TYPES(opts.dtype().toScalarType(), "ban_attend_backward", [&] {
          AttendBackwardArgs<scalar_t> p{d_rows.data_ptr<scalar_t>(),
                                         ek.data_ptr<scalar_t>(),
                                         keys2.data_ptr<scalar_t>(),
                                         eq.data_ptr<scalar_t>(),
                                         q.data_ptr<scalar_t>(),
                                         v2.data_ptr<scalar_t>(),
                                         memory.data_ptr<scalar_t>(),
                                         alpha.data_ptr<scalar_t>(),
                                         exact.data_ptr<bool>(),
                                         d_memory.data_ptr<scalar_t>(),
                                         d_keys2.data_ptr<scalar_t>(),
                                         dq.data_ptr<scalar_t>(),
                                         d_v2_partial.data_ptr<scalar_t>(),
                                         M + H,
                                         D,
                                         B,
                                         T,
                                         A,
                                         M};
          attend_backward(p);
        });
        at::bmm_out(dhc, dq, w_query2);
        dh.add_(dhc.narrow(2, 0, H));
        dc.add_(dhc.narrow(2, H, H));
      }
    }

    // Weight gradients: one matmul over all steps each.
    const Tensor inputs_by_dir =
        rows.slice(0, 0, S).narrow(3, 0, M + H).permute({1, 3, 0, 2}).reshape({D, M + H, S * B});
    const Tensor d_gates_by_dir = d_gates.permute({1, 0, 2, 3}).reshape({D, S * B, G});
    Tensor d_w_rows_t = torch::bmm(inputs_by_dir, d_gates_by_dir);  // [D, M + H, G]
    Tensor d_w_query2_t, d_v2;
    if (learned) {
      const Tensor hc_by_dir = rows.slice(0, 0, S).narrow(3, M, 2 * H).permute({1, 3, 0, 2}).reshape({D, 2 * H, S * B});
      const Tensor dq_by_dir = d_q2.permute({1, 0, 2, 3}).reshape({D, S * B, A});
      d_w_query2_t = torch::bmm(hc_by_dir, dq_by_dir);  // [D, 2H, A]
      d_v2 = d_v2_partial.sum(1);                       // [D, A]
    }
    return {d_memory, d_keys2, d_gates, d_w_rows_t, d_w_query2_t, d_v2, Tensor()};
  }
};

Tensor uniform_init(Tensor t, double bound) {
  torch::NoGradGuard no_grad;
  t.uniform_(-bound, bound);
  return t;
}

}  // namespace

// ---- cell ----------------------------------------------------------------------------------

AttentionLSTMCellImpl::AttentionLSTMCellImpl(const AttentionLSTMOptions& options_) : options(options_) {
  check_options(options);
  reset();
}

void AttentionLSTMCellImpl::reset() {
  const int64_t D = options.input_size(), H = options.hidden_size(), A = options.attention_size();
  // torch::nn::LSTM's initialisation: U(-1/sqrt(H), 1/sqrt(H)) for every parameter.
  const double bound = 1.0 / std::sqrt(static_cast<double>(H));
  weight_ih = register_parameter("weight_ih", uniform_init(torch::empty({4 * H, D}), bound));
  if (options.input_feeding() == InputFeeding::AttendedAndCurrent)
    weight_current = register_parameter("weight_current", uniform_init(torch::empty({4 * H, D}), bound));
  weight_hh = register_parameter("weight_hh", uniform_init(torch::empty({4 * H, H}), bound));
  bias = register_parameter("bias", uniform_init(torch::empty({4 * H}), bound));
  attention_state = register_parameter("attention_state", uniform_init(torch::empty({A, 2 * H}), bound));
  attention_input = register_parameter("attention_input",
                                       uniform_init(torch::empty({A, D}), 1.0 / std::sqrt(static_cast<double>(D))));
  attention_vector =
      register_parameter("attention_vector", uniform_init(torch::empty({A}), 1.0 / std::sqrt(static_cast<double>(A))));
}

void AttentionLSTMCellImpl::pretty_print(std::ostream& stream) const {
  stream << "ban::nn::AttentionLSTMCell(input_size=" << options.input_size()
         << ", hidden_size=" << options.hidden_size() << ", attention_size=" << options.attention_size()
         << ", input_feeding=" << to_string(options.input_feeding()) << ", attention=" << to_string(options.attention())
         << ")";
}

AttentionProjections AttentionLSTMCellImpl::project(const Tensor& memory) const {
  check_memory(memory, options);
  AttentionProjections p;
  p.keys = torch::matmul(memory, attention_input.t());
  p.values = torch::matmul(memory, weight_ih.t());
  p.current = weight_current.defined() ? torch::matmul(memory, weight_current.t()) + bias
                                       : bias.expand({memory.size(0), memory.size(1), bias.size(0)});
  return p;
}

std::tuple<Tensor, Tensor, Tensor> AttentionLSTMCellImpl::step(const AttentionProjections& p, int64_t t,
                                                               const Tensor& h, const Tensor& c) const {
  const int64_t B = p.values.size(0), T = p.values.size(1);
  if (t < 0 || t >= T) throw ArgumentError("attention LSTM step: frame " + std::to_string(t) + " out of range");
  Tensor attended, alpha;
  switch (options.attention()) {
    case AttentionMode::Learned: {
      const Tensor q = torch::matmul(torch::cat({h, c}, 1), attention_state.t());  // [B, A]
      const Tensor z = torch::tanh(p.keys + q.unsqueeze(1));                       // [B, T, A]
      alpha = torch::softmax(torch::matmul(z, attention_vector), 1);               // [B, T]
      attended = torch::bmm(alpha.unsqueeze(1), p.values).squeeze(1);              // [B, 4H]
      break;
    }
    case AttentionMode::Uniform:
      alpha = torch::full({B, T}, 1.0 / static_cast<double>(T), p.values.options());
      attended = p.values.mean(1);
      break;
    case AttentionMode::CurrentFrame:
      alpha = torch::zeros({B, T}, p.values.options());
      alpha.select(1, t).fill_(1.0);
      attended = p.values.select(1, t);
      break;
  }
  const Tensor gates = attended + p.current.select(1, t) + torch::matmul(h, weight_hh.t());
  const auto chunks = gates.chunk(4, 1);
  const Tensor i = torch::sigmoid(chunks[0]), f = torch::sigmoid(chunks[1]), g = torch::tanh(chunks[2]),
               o = torch::sigmoid(chunks[3]);
  Tensor c_new = f * c + i * g;
  Tensor h_new = o * torch::tanh(c_new);
  return {h_new, c_new, alpha};
}

// ---- layers --------------------------------------------------------------------------------

AttentionLSTMLayerImpl::AttentionLSTMLayerImpl(const AttentionLSTMOptions& options_, bool reverse_)
    : options(options_), reverse(reverse_) {
  reset();
}

void AttentionLSTMLayerImpl::reset() { cell = register_module("cell", AttentionLSTMCell(options)); }

void AttentionLSTMLayerImpl::pretty_print(std::ostream& stream) const {
  stream << (reverse ? "ban::nn::ReverseAttentionLSTMLayer" : "ban::nn::AttentionLSTMLayer");
}

AttentionLSTMOutput AttentionLSTMLayerImpl::forward(const Tensor& memory, bool with_attention) {
  const AttentionProjections p = cell->project(memory);
  const int64_t B = memory.size(0), T = memory.size(1), H = options.hidden_size();
  Tensor h = torch::zeros({B, H}, memory.options()), c = torch::zeros({B, H}, memory.options());
  std::vector<Tensor> outputs(static_cast<size_t>(T)), alphas(static_cast<size_t>(T));
  for (int64_t k = 0; k < T; ++k) {
    const int64_t t = reverse ? T - 1 - k : k;
    auto [h_new, c_new, alpha] = cell->step(p, t, h, c);
    h = h_new;
    c = c_new;
    outputs[static_cast<size_t>(t)] = h;
    alphas[static_cast<size_t>(t)] = alpha;
  }
  AttentionLSTMOutput out;
  out.output = torch::stack(outputs, 1);
  if (with_attention) out.attention = torch::stack(alphas, 1).detach();
  return out;
}

// ---- bidirectional -------------------------------------------------------------------------

BidirectionalAttentionLSTMImpl::BidirectionalAttentionLSTMImpl(const AttentionLSTMOptions& options_)
    : options(options_) {
  reset();
}

void BidirectionalAttentionLSTMImpl::reset() {
  forward_layer = register_module("forward_layer", AttentionLSTMLayer(options));
  backward_layer = register_module("backward_layer", ReverseAttentionLSTMLayer(options));
}

void BidirectionalAttentionLSTMImpl::pretty_print(std::ostream& stream) const {
  stream << "ban::nn::BidirectionalAttentionLSTM(input_size=" << options.input_size()
         << ", hidden_size=" << options.hidden_size() << ", attention_size=" << options.attention_size()
         << ", input_feeding=" << to_string(options.input_feeding()) << ", attention=" << to_string(options.attention())
         << ")";
}

void BidirectionalAttentionLSTMImpl::set_attention_mode(AttentionMode mode) {
  options.attention(mode);
  forward_layer->options.attention(mode);
  forward_layer->cell->options.attention(mode);
  backward_layer->options.attention(mode);
  backward_layer->cell->options.attention(mode);
}

AttentionLSTMOutput BidirectionalAttentionLSTMImpl::forward_reference(const Tensor& memory, bool with_attention) {
  AttentionLSTMOutput f = forward_layer->forward(memory, with_attention);
  AttentionLSTMOutput b = backward_layer->forward(memory, with_attention);
  AttentionLSTMOutput out;
  out.output = torch::cat({f.output, b.output}, 2);
  if (with_attention) out.attention = torch::stack({f.attention, b.attention}, 1);
  return out;
}

AttentionLSTMOutput BidirectionalAttentionLSTMImpl::forward(const Tensor& memory_in, bool with_attention) {
  check_memory(memory_in, options);
  const AttentionLSTMCellImpl& cf = *forward_layer->cell;
  const AttentionLSTMCellImpl& cb = *backward_layer->cell;
  const Tensor memory = memory_in.contiguous();
  const int64_t B = memory.size(0), T = memory.size(1), Din = memory.size(2);
  const int64_t H = options.hidden_size(), G = 4 * H, A = options.attention_size();
  const bool learned = options.attention() == AttentionMode::Learned;
  const bool feed = options.input_feeding() == InputFeeding::AttendedAndCurrent;

  // All projections of the memory that do not depend on the state, both directions, in one
  // matmul over all frames. With learned attention the attended input is projected per step
  // instead (W_ih m~_t): projecting m_i first would make the per-step sum 4H wide, not M.
  std::vector<Tensor> weights;
  if (learned)
    weights.insert(weights.end(), {cf.attention_input * 2.0, cb.attention_input * 2.0});
  else
    weights.insert(weights.end(), {cf.weight_ih, cb.weight_ih});
  if (feed) weights.insert(weights.end(), {cf.weight_current, cb.weight_current});
  const Tensor projected = torch::matmul(memory.view({B * T, Din}), torch::cat(weights, 0).t());
  int64_t col = 0;
  auto take = [&](int64_t width) {  // [B*T, 2*width] -> [2, B, T, width]
    Tensor part = projected.narrow(1, col, 2 * width).view({B, T, 2, width}).permute({2, 0, 1, 3});
    col += 2 * width;
    return part;
  };
  const Tensor first = take(learned ? A : G);
  const Tensor keys2 = learned ? first.contiguous() : Tensor();
  const Tensor values = learned ? Tensor() : first;  // W_ih m_i when the attention is pinned

  // Per-step inputs in step order: forward direction frame k, backward direction frame T-1-k.
  const Tensor bias = torch::stack({cf.bias, cb.bias}, 0).view({1, 2, 1, G});
  auto in_step_order = [&](const Tensor& per_dir) {  // [2, B, T, G] -> [T, 2, B, G]
    return torch::stack({per_dir[0].transpose(0, 1), per_dir[1].flip({1}).transpose(0, 1)}, 1);
  };
  Tensor current;
  if (feed) current = in_step_order(take(G)) + bias;
  if (options.attention() == AttentionMode::CurrentFrame) {
    current = current.defined() ? current + in_step_order(values) : in_step_order(values) + bias;
  } else if (options.attention() == AttentionMode::Uniform) {
    const Tensor mean = values.mean(2).unsqueeze(0);  // [1, 2, B, G]
    current = current.defined() ? current + mean : (mean + bias).expand({T, 2, B, G});
  } else if (!current.defined()) {
    current = bias.expand({T, 2, B, G});
  }

  Tensor w_rows_t, w_query2_t, v2;
  if (learned) {
    w_rows_t = torch::stack(
        {torch::cat({cf.weight_ih.t(), cf.weight_hh.t()}, 0), torch::cat({cb.weight_ih.t(), cb.weight_hh.t()}, 0)},
        0);                                                                                // [2, M + H, G]
    w_query2_t = torch::stack({cf.attention_state.t(), cb.attention_state.t()}, 0) * 2.0;  // [2, 2H, A]
    v2 = torch::stack({cf.attention_vector, cb.attention_vector}, 0) * 2.0;                // [2, A]
  } else {
    w_rows_t = torch::stack({cf.weight_hh.t(), cb.weight_hh.t()}, 0);  // [2, H, G]
  }

  Tensor h_steps, alpha_steps;
  const int64_t M = learned ? Din : 0;
  const bool needs_graph =
      torch::GradMode::is_enabled() && (memory.requires_grad() || current.requires_grad() || w_rows_t.requires_grad());
  if (needs_graph) {
    // Function::apply in LibTorch 1.13 cannot take undefined inputs: unused ones are empty.
    const Tensor none = torch::empty({0}, memory.options());
    auto outs = FusedAttentionLSTM::apply(learned ? memory : none, learned ? keys2 : none, current, w_rows_t,
                                          learned ? w_query2_t : none, learned ? v2 : none, learned);
    h_steps = outs[0];
    alpha_steps = learned ? outs[1] : Tensor();
  } else {
    torch::NoGradGuard no_grad;
    Recurrence r =
        run_recurrence(memory, keys2, current, w_rows_t.contiguous(), learned ? w_query2_t.contiguous() : Tensor(),
                       learned ? v2.contiguous() : Tensor(), learned, /*keep_steps=*/false);
    h_steps = r.rows.slice(0, 1).narrow(3, M, H);
    alpha_steps = r.alpha;
  }
  // [T, 2, B, H] in step order -> [B, T, 2H] aligned with frames.
  const Tensor fwd = h_steps.select(1, 0).transpose(0, 1);
  const Tensor bwd = h_steps.select(1, 1).flip({0}).transpose(0, 1);
  AttentionLSTMOutput out;
  out.output = torch::cat({fwd, bwd}, 2);
  if (with_attention) {
    Tensor alpha;
    if (learned) {
      alpha = torch::stack({alpha_steps.select(1, 0), alpha_steps.select(1, 1).flip({0})}, 0);  // [2, T, B, T]
      alpha = alpha.permute({2, 0, 1, 3});
    } else if (options.attention() == AttentionMode::Uniform) {
      alpha = torch::full({B, 2, T, T}, 1.0 / static_cast<double>(T), memory.options());
    } else {
      alpha = torch::eye(T, memory.options()).expand({B, 2, T, T});
    }
    out.attention = alpha.detach().contiguous();
  }
  return out;
}

}  // namespace ban::nn
