#include "lasso.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ban/error.hpp"

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define BAN_LASSO_AVX2 1
#define BAN_AVX2 __attribute__((target("avx2,fma")))
#else
#define BAN_LASSO_AVX2 0
#endif

namespace ban::fill_detail {

namespace {

using Eigen::Index;
using Eigen::MatrixXf;
using Eigen::VectorXf;

// ||D||_2^2 by power iteration, times 1.01 (a small overestimate is safe); 0 for D = 0.
float lipschitz(const MatrixXf& D) {
  const Index N = D.cols();
  VectorXf v = VectorXf::Ones(N) / std::sqrt(static_cast<float>(N));
  float L = 0.0f;
  for (int it = 0; it < 50; ++it) {
    VectorXf u = D.transpose() * (D * v);
    const float n = u.norm();
    if (n == 0.0f) break;
    if (std::abs(n - L) <= 1e-6f * n) {
      L = n;
      break;
    }
    L = n;
    v = u / n;
  }
  return L * 1.01f;
}

// What every kernel gets: the problem, per column the threshold lambda_b / L, and the settings.
struct Fista {
  const MatrixXf& D;
  MatrixXf DtY;
  VectorXf threshold;
  float L;
  const LassoSettings& settings;
};

MatrixXf fista_portable(const Fista& p) {
  const MatrixXf& D = p.D;
  const Index N = D.cols(), B = p.DtY.cols();
  const bool use_gram = N <= 2 * D.rows();  // N x N Gram: cheaper than two products per step when N is small
  const MatrixXf G = use_gram ? MatrixXf(D.transpose() * D) : MatrixXf();
  MatrixXf A = MatrixXf::Zero(N, B), A_prev = A, Z = A, grad(N, B);
  float t = 1.0f;
  for (std::size_t it = 0; it < p.settings.max_iterations; ++it) {
    if (use_gram) {
      grad.noalias() = G * Z;
    } else {
      grad.noalias() = D.transpose() * (D * Z);
    }
    grad -= p.DtY;
    A_prev.swap(A);
    A = Z - grad / p.L;
    for (Index b = 0; b < B; ++b) {
      const float thr = p.threshold(b);
      A.col(b) = A.col(b).unaryExpr([thr](float x) { return x > thr ? x - thr : (x < -thr ? x + thr : 0.0f); });
    }
    const float t_next = 0.5f * (1.0f + std::sqrt(1.0f + 4.0f * t * t));
    Z = A + ((t - 1.0f) / t_next) * (A - A_prev);
    t = t_next;
    const float scale = std::max(A.cwiseAbs().maxCoeff(), 1e-30f);
    if ((A - A_prev).cwiseAbs().maxCoeff() <= static_cast<float>(p.settings.tolerance) * scale) break;
  }
  return A;
}

#if BAN_LASSO_AVX2

// D twice, zero-padded to whole 8-float vectors: atom i's column at atoms[i * rows_padded], and
// row r at rows[r * atoms_padded].
struct Packed {
  Index n = 0, n_padded = 0, N = 0, N_padded = 0;
  std::vector<float> atoms, rows;
};

Packed pack(const MatrixXf& D) {
  Packed p;
  p.n = D.rows();
  p.N = D.cols();
  p.n_padded = (p.n + 7) / 8 * 8;
  p.N_padded = (p.N + 7) / 8 * 8;
  p.atoms.assign(static_cast<std::size_t>(p.N_padded * p.n_padded), 0.0f);
  p.rows.assign(static_cast<std::size_t>(p.n * p.N_padded), 0.0f);
  for (Index i = 0; i < p.N; ++i)
    for (Index r = 0; r < p.n; ++r) {
      p.atoms[static_cast<std::size_t>(i * p.n_padded + r)] = D(r, i);
      p.rows[static_cast<std::size_t>(r * p.N_padded + i)] = D(r, i);
    }
  return p;
}

// u[0, 8 NV) = sum_i z_i atom_i[0, 8 NV) in registers; zero codes are skipped (adding 0 is exact).
template <int NV>
BAN_AVX2 void product_rows(const float* atoms, Index stride, Index N, const float* z, float* u) {
  __m256 acc[NV];
  for (int v = 0; v < NV; ++v) acc[v] = _mm256_setzero_ps();
  for (Index i = 0; i < N; ++i) {
    if (z[i] == 0.0f) continue;
    const __m256 zi = _mm256_set1_ps(z[i]);
    const float* d = atoms + i * stride;
    for (int v = 0; v < NV; ++v) acc[v] = _mm256_fmadd_ps(_mm256_loadu_ps(d + 8 * v), zi, acc[v]);
  }
  for (int v = 0; v < NV; ++v) _mm256_storeu_ps(u + 8 * v, acc[v]);
}

// u = D z, 96 rows (12 registers) at a time.
BAN_AVX2 void product(const Packed& p, const float* z, float* u) {
  for (Index r0 = 0; r0 < p.n_padded; r0 += 96) {
    const float* a = p.atoms.data() + r0;
    switch (std::min<Index>(12, (p.n_padded - r0) / 8)) {
      case 1:
        product_rows<1>(a, p.n_padded, p.N, z, u + r0);
        break;
      case 2:
        product_rows<2>(a, p.n_padded, p.N, z, u + r0);
        break;
      case 3:
        product_rows<3>(a, p.n_padded, p.N, z, u + r0);
        break;
      case 4:
        product_rows<4>(a, p.n_padded, p.N, z, u + r0);
        break;
      case 5:
        product_rows<5>(a, p.n_padded, p.N, z, u + r0);
        break;
      case 6:
        product_rows<6>(a, p.n_padded, p.N, z, u + r0);
        break;
      case 7:
        product_rows<7>(a, p.n_padded, p.N, z, u + r0);
        break;
      case 8:
        product_rows<8>(a, p.n_padded, p.N, z, u + r0);
        break;
      case 9:
        product_rows<9>(a, p.n_padded, p.N, z, u + r0);
        break;
      case 10:
        product_rows<10>(a, p.n_padded, p.N, z, u + r0);
        break;
      case 11:
        product_rows<11>(a, p.n_padded, p.N, z, u + r0);
        break;
      default:
        product_rows<12>(a, p.n_padded, p.N, z, u + r0);
        break;
    }
  }
}

// One column's step: per vector of 8 codes, grad = D^T u - D^T y, a = soft(z - grad / L, thr),
// z = a + beta (a - a_prev); running maxima of |a - a_prev| and |a|.
struct ColumnStep {
  const float *u, *dty;
  float *z, *a;
  float threshold;
  __m256 L, beta;
  __m256 max_change, max_code;
};

template <int K>
BAN_AVX2 void step_codes(const Packed& p, Index i0, ColumnStep& s) {
  __m256 acc[K];
  for (int k = 0; k < K; ++k) acc[k] = _mm256_sub_ps(_mm256_setzero_ps(), _mm256_loadu_ps(s.dty + i0 + 8 * k));
  for (Index r = 0; r < p.n; ++r) {
    const __m256 ur = _mm256_set1_ps(s.u[r]);
    const float* d = p.rows.data() + r * p.N_padded + i0;
    for (int k = 0; k < K; ++k) acc[k] = _mm256_fmadd_ps(_mm256_loadu_ps(d + 8 * k), ur, acc[k]);
  }
  const __m256 zero = _mm256_setzero_ps(), sign = _mm256_set1_ps(-0.0f), threshold = _mm256_set1_ps(s.threshold);
  for (int k = 0; k < K; ++k) {
    float* z = s.z + i0 + 8 * k;
    float* a = s.a + i0 + 8 * k;
    const __m256 x = _mm256_sub_ps(_mm256_loadu_ps(z), _mm256_div_ps(acc[k], s.L));
    const __m256 code = _mm256_add_ps(_mm256_max_ps(_mm256_sub_ps(x, threshold), zero),
                                      _mm256_min_ps(_mm256_add_ps(x, threshold), zero));
    const __m256 change = _mm256_sub_ps(code, _mm256_loadu_ps(a));
    _mm256_storeu_ps(a, code);
    _mm256_storeu_ps(z, _mm256_fmadd_ps(s.beta, change, code));
    s.max_change = _mm256_max_ps(s.max_change, _mm256_andnot_ps(sign, change));
    s.max_code = _mm256_max_ps(s.max_code, _mm256_andnot_ps(sign, code));
  }
}

BAN_AVX2 float horizontal_max(__m256 v) {
  alignas(32) float x[8];
  _mm256_store_ps(x, v);
  return *std::max_element(x, x + 8);
}

BAN_AVX2 MatrixXf fista_avx2(const Fista& f) {
  const Packed p = pack(f.D);
  const Index B = f.DtY.cols(), stride = p.N_padded;
  std::vector<float> z(static_cast<std::size_t>(stride * B), 0.0f), a = z, dty = z;
  for (Index b = 0; b < B; ++b)
    for (Index i = 0; i < p.N; ++i) dty[static_cast<std::size_t>(b * stride + i)] = f.DtY(i, b);
  std::vector<float> u(static_cast<std::size_t>(p.n_padded * B));
  float t = 1.0f;
  for (std::size_t it = 0; it < f.settings.max_iterations; ++it) {
    const float t_next = 0.5f * (1.0f + std::sqrt(1.0f + 4.0f * t * t));
    ColumnStep s{};
    s.L = _mm256_set1_ps(f.L);
    s.beta = _mm256_set1_ps((t - 1.0f) / t_next);
    s.max_change = s.max_code = _mm256_setzero_ps();
    for (Index b = 0; b < B; ++b) product(p, z.data() + b * stride, u.data() + b * p.n_padded);
    // Atoms outer, columns inner: a block's rows of D (n x 64 floats) stay in L1 for every column.
    auto column = [&](Index b) {
      s.u = u.data() + b * p.n_padded;
      s.z = z.data() + b * stride;
      s.a = a.data() + b * stride;
      s.dty = dty.data() + b * stride;
      s.threshold = f.threshold(b);
    };
    Index i0 = 0;
    for (; i0 + 64 <= stride; i0 += 64)
      for (Index b = 0; b < B; ++b) column(b), step_codes<8>(p, i0, s);
    for (; i0 < stride; i0 += 8)
      for (Index b = 0; b < B; ++b) column(b), step_codes<1>(p, i0, s);
    t = t_next;
    const float scale = std::max(horizontal_max(s.max_code), 1e-30f);
    if (horizontal_max(s.max_change) <= static_cast<float>(f.settings.tolerance) * scale) break;
  }
  MatrixXf A(p.N, B);
  for (Index b = 0; b < B; ++b)
    for (Index i = 0; i < p.N; ++i) A(i, b) = a[static_cast<std::size_t>(b * stride + i)];
  return A;
}

#endif  // BAN_LASSO_AVX2

}  // namespace

bool lasso_avx2_available() {
#if BAN_LASSO_AVX2
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
#else
  return false;
#endif
}

MatrixXf lasso_codes(const MatrixXf& D, const MatrixXf& Y, const LassoSettings& settings, LassoKernel kernel) {
  if (D.rows() != Y.rows()) throw ArgumentError("lasso: the dictionary and the observations differ in rows");
  if (kernel == LassoKernel::Avx2 && !lasso_avx2_available())
    throw ArgumentError("lasso: this CPU or build has no AVX2 and FMA");
  const Index N = D.cols(), B = Y.cols();
  const float L = lipschitz(D);
  if (!(L > 0.0f)) return MatrixXf::Zero(N, B);
  Fista f{D, D.transpose() * Y, VectorXf(B), L, settings};
  for (Index b = 0; b < B; ++b)
    f.threshold(b) = static_cast<float>(settings.lambda) * f.DtY.col(b).cwiseAbs().maxCoeff() / L;
#if BAN_LASSO_AVX2
  if (kernel != LassoKernel::Portable && lasso_avx2_available()) return fista_avx2(f);
#endif
  return fista_portable(f);
}

}  // namespace ban::fill_detail
