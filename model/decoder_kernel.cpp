#include "model/decoder_kernel.h"

#include <Eigen/Core>
#include <stdexcept>
#include <utility>

namespace mojo::model {

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowVector = Eigen::Matrix<float, 1, Eigen::Dynamic>;
using RowArray = Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const RowMatrix>;

std::string sizeError(const char* what, std::size_t got, std::size_t expected) {
  return std::string("decoder kernel: ") + what + " holds " + std::to_string(got) +
         " values, expected " + std::to_string(expected);
}

}  // namespace

std::string DecoderKernelWeights::check() const {
  if (hidden < 1 || dims < 1 || latent_dims < 1)
    return "decoder kernel: hidden, latent_dims and dims must be positive";
  const std::size_t H = hidden, D = dims, L = latent_dims;
  if (w_hh.size() != H * 3 * H) return sizeError("w_hh", w_hh.size(), H * 3 * H);
  if (b_hh.size() != 3 * H) return sizeError("b_hh", b_hh.size(), 3 * H);
  if (w_h.size() != H * 3 * H) return sizeError("w_h", w_h.size(), H * 3 * H);
  if (w_z.size() != L * 3 * H) return sizeError("w_z", w_z.size(), L * 3 * H);
  if (w_y.size() != D * 3 * H) return sizeError("w_y", w_y.size(), D * 3 * H);
  if (b_ih.size() != 3 * H) return sizeError("b_ih", b_ih.size(), 3 * H);
  if (head.empty()) return "decoder kernel: no output layer";
  int in = hidden;
  for (const Layer& l : head) {
    if (l.in != in || l.out < 1) return "decoder kernel: layer widths do not chain";
    const std::size_t n = static_cast<std::size_t>(l.in) * l.out;
    if (l.w.size() != n) return sizeError("a layer's w", l.w.size(), n);
    if (l.b.size() != static_cast<std::size_t>(l.out))
      return sizeError("a layer's b", l.b.size(), l.out);
    in = l.out;
  }
  if (in != dims) return "decoder kernel: the output layer is not D wide";
  if (carry_velocity && (!residual || dims % 3 != 0))
    return "decoder kernel: carry_velocity needs a residual output of 3 x points";
  return {};
}

struct DecoderKernel::Weights {
  RowMatrix w_hh, w_h, w_z, w_y;  // [H, 3H], [H, 3H], [L, 3H], [D, 3H]
  RowVector b_hh, b_ih;           // [3H]
  std::vector<RowMatrix> head_w;
  std::vector<RowVector> head_b;
};

// The work matrices of one batch of K samples, allocated once per batch.
struct DecoderKernel::Batch::Buffers {
  RowMatrix base;                   // [K, 3H]: b_ih + h_x W_h
  RowMatrix latents;                // [F K, L]
  RowMatrix state, gh, gi;          // [K, H], [K, 3H], [K, 3H]
  RowArray r, z, n;                 // the gates, [K, H] each
  std::vector<RowMatrix> head_out;  // [K, out] per layer
  RowMatrix before;                 // [K, D]: the frame before y_prev (carry_velocity)
  RowMatrix carry;                  // [K, 2]: the horizontal step carry_velocity adds
};

DecoderKernel::DecoderKernel(DecoderKernelWeights w)
    : weights_(std::move(w)), eigen_(std::make_unique<Weights>()) {
  if (const std::string e = weights_.check(); !e.empty()) throw std::invalid_argument(e);
  const int H = weights_.hidden, D = weights_.dims, L = weights_.latent_dims;
  Weights& k = *eigen_;
  k.w_hh = ConstMap(weights_.w_hh.data(), H, 3 * H);
  k.w_h = ConstMap(weights_.w_h.data(), H, 3 * H);
  k.w_z = ConstMap(weights_.w_z.data(), L, 3 * H);
  k.w_y = ConstMap(weights_.w_y.data(), D, 3 * H);
  k.b_hh = Eigen::Map<const RowVector>(weights_.b_hh.data(), 3 * H);
  k.b_ih = Eigen::Map<const RowVector>(weights_.b_ih.data(), 3 * H);
  for (const auto& l : weights_.head) {
    k.head_w.emplace_back(ConstMap(l.w.data(), l.in, l.out));
    k.head_b.emplace_back(Eigen::Map<const RowVector>(l.b.data(), l.out));
  }
}

DecoderKernel::~DecoderKernel() = default;

const char* DecoderKernel::instructionSet() {
#if defined(__AVX512F__)
  return "AVX-512";
#elif defined(__AVX2__) && defined(__FMA__)
  return "AVX2+FMA";
#elif defined(__AVX__)
  return "AVX";
#else
  return "SSE2";
#endif
}

DecoderKernel::Batch DecoderKernel::start(int samples, int frames, const float* h_x,
                                          const float* latents, const float* state,
                                          const float* y_before) const {
  return Batch(this, samples, frames, h_x, latents, state, y_before);
}

DecoderKernel::Batch::Batch(const DecoderKernel* kernel, int samples, int frames, const float* h_x,
                            const float* latents, const float* state, const float* y_before)
    : kernel_(kernel), samples_(samples), frames_(frames), buffers_(std::make_unique<Buffers>()) {
  if (samples < 1 || frames < 1)
    throw std::invalid_argument("decoder kernel: samples and frames must be positive");
  if (kernel->weights_.carry_velocity && !y_before)
    throw std::invalid_argument("decoder kernel: carry_velocity needs the frame before y_prev");
  const DecoderKernelWeights& w = kernel->weights_;
  const Weights& k = *kernel->eigen_;
  const int H = w.hidden, L = w.latent_dims;
  Buffers& b = *buffers_;
  b.base.noalias() = ConstMap(h_x, samples, H) * k.w_h;
  b.base.rowwise() += k.b_ih;
  b.latents = ConstMap(latents, static_cast<Eigen::Index>(frames) * samples, L);
  b.state = ConstMap(state, samples, H);
  b.gh.resize(samples, 3 * H);
  b.gi.resize(samples, 3 * H);
  b.r.resize(samples, H), b.z.resize(samples, H), b.n.resize(samples, H);
  b.head_out.resize(w.head.size());
  for (std::size_t l = 0; l < w.head.size(); ++l) b.head_out[l].resize(samples, w.head[l].out);
  if (w.carry_velocity) {
    b.before = ConstMap(y_before, samples, w.dims);
    b.carry.setZero(samples, 2);
  }
}

DecoderKernel::Batch::Batch(Batch&&) noexcept = default;
DecoderKernel::Batch& DecoderKernel::Batch::operator=(Batch&&) noexcept = default;
DecoderKernel::Batch::~Batch() = default;

void DecoderKernel::Batch::step(int i, const float* y_prev, float* y) {
  if (i < 0 || i >= frames_) throw std::out_of_range("decoder kernel: frame out of range");
  const DecoderKernelWeights& w = kernel_->weights_;
  const Weights& k = *kernel_->eigen_;
  const int K = samples_, H = w.hidden, D = w.dims;
  Buffers& b = *buffers_;
  const ConstMap yp(y_prev, K, D);
  // The GRU cell (LibTorch's gate order r, z, n): gi = base + z_i W_z + y_prev W_y, gh = s W_hh +
  // b.
  b.gh.noalias() = b.state * k.w_hh;
  b.gh.rowwise() += k.b_hh;
  b.gi = b.base;
  b.gi.noalias() += b.latents.middleRows(static_cast<Eigen::Index>(i) * K, K) * k.w_z;
  b.gi.noalias() += yp * k.w_y;
  b.r = (b.gi.leftCols(H) + b.gh.leftCols(H)).array().logistic();
  b.z = (b.gi.middleCols(H, H) + b.gh.middleCols(H, H)).array().logistic();
  b.n = (b.gi.rightCols(H).array() + b.r * b.gh.rightCols(H).array()).tanh();
  b.state.array() = b.n + b.z * (b.state.array() - b.n);  // (1 - z) n + z s
  // The head: tanh layers, then the output layer.
  const RowMatrix* in = &b.state;
  for (std::size_t l = 0; l < k.head_w.size(); ++l) {
    RowMatrix& out = b.head_out[l];
    out.noalias() = *in * k.head_w[l];
    out.rowwise() += k.head_b[l];
    if (w.head[l].tanh) out.array() = out.array().tanh();
    in = &out;
  }
  Eigen::Map<RowMatrix> yo(y, K, D);
  if (w.carry_velocity) {
    // The centroid's horizontal step per sample, then y = y_prev + head + step; y_prev is kept
    // as the next step's frame before (copied first: y may alias y_prev).
    const int points = D / 3;
    const bool measure = i == 0 || !w.carry_history;
    for (int k = 0; k < K; ++k) {
      if (measure) {
        float sx = 0, sy = 0;
        for (int p = 0; p < points; ++p) {
          sx += yp(k, 3 * p) - b.before(k, 3 * p);
          sy += yp(k, 3 * p + 1) - b.before(k, 3 * p + 1);
        }
        b.carry(k, 0) = sx / points, b.carry(k, 1) = sy / points;
      }
      b.before.row(k) = yp.row(k);
      const float sx = b.carry(k, 0), sy = b.carry(k, 1);
      for (int p = 0; p < points; ++p) {
        yo(k, 3 * p) = b.before(k, 3 * p) + (*in)(k, 3 * p) + sx;
        yo(k, 3 * p + 1) = b.before(k, 3 * p + 1) + (*in)(k, 3 * p + 1) + sy;
        yo(k, 3 * p + 2) = b.before(k, 3 * p + 2) + (*in)(k, 3 * p + 2);
      }
    }
  } else if (w.residual) {
    yo = yp + *in;  // element-wise, so y may alias y_prev
  } else {
    yo = *in;
  }
}

void DecoderKernel::Batch::run(const float* y0, float* out) {
  const std::size_t frame = static_cast<std::size_t>(samples_) * kernel_->weights_.dims;
  for (int i = 0; i < frames_; ++i) step(i, i == 0 ? y0 : out + (i - 1) * frame, out + i * frame);
}

}  // namespace mojo::model
