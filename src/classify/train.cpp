// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/classify/train.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "surfgrasp/core/random.hpp"

namespace surfgrasp {
namespace {

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;
constexpr int K = kPrimitiveClassCount;
constexpr int H = kMlpHidden;

struct Params {
  MatX w1;  // H x D
  VecX b1;  // H
  MatX w2;  // K x H
  VecX b2;  // K
};

struct Adam {
  Params m, v;
  int t = 0;
};

Params zeros_like(const Params& p) {
  return Params{MatX::Zero(p.w1.rows(), p.w1.cols()), VecX::Zero(p.b1.size()), MatX::Zero(p.w2.rows(), p.w2.cols()),
                VecX::Zero(p.b2.size())};
}

// Weighted mean cross entropy (+ L2) over the columns of Z (standardised inputs, D x N) and,
// when `grad` is given, its gradient.
double loss(const Params& p, const MatX& Z, const std::vector<int>& y, const VecX& w, double decay, Params* grad,
            double* accuracy) {
  const Index n = static_cast<Index>(Z.cols());
  const MatX A = (p.w1 * Z).colwise() + p.b1;
  const MatX Hd = A.array().tanh().matrix();
  MatX S = (p.w2 * Hd).colwise() + p.b2;
  double total = 0.0, wsum = 0.0;
  Index correct = 0;
  for (Index i = 0; i < n; ++i) {
    const double top = S.col(i).maxCoeff();
    Index arg;
    S.col(i).maxCoeff(&arg);
    correct += arg == y[static_cast<std::size_t>(i)];
    S.col(i) = (S.col(i).array() - top).exp().matrix();
    const double sum = S.col(i).sum();
    S.col(i) /= sum;  // now the softmax probabilities
    const double wi = w(y[static_cast<std::size_t>(i)]);
    total -= wi * std::log(std::max(S(y[static_cast<std::size_t>(i)], i), 1e-300));
    wsum += wi;
  }
  if (accuracy) *accuracy = n > 0 ? double(correct) / double(n) : 0.0;
  const double l2 = 0.5 * decay * (p.w1.squaredNorm() + p.w2.squaredNorm());
  if (!grad) return total / wsum + l2;
  // dL/dS = w_i (P - onehot) / wsum
  MatX dS = S;
  for (Index i = 0; i < n; ++i) {
    dS(y[static_cast<std::size_t>(i)], i) -= 1.0;
    dS.col(i) *= w(y[static_cast<std::size_t>(i)]) / wsum;
  }
  grad->w2 = dS * Hd.transpose() + decay * p.w2;
  grad->b2 = dS.rowwise().sum();
  const MatX dA = ((p.w2.transpose() * dS).array() * (1.0 - Hd.array().square())).matrix();
  grad->w1 = dA * Z.transpose() + decay * p.w1;
  grad->b1 = dA.rowwise().sum();
  return total / wsum + l2;
}

template <class M>
void adam_step(M& x, M& m, M& v, const M& g, double lr, int t) {
  constexpr double b1 = 0.9, b2 = 0.999, eps = 1e-8;
  m = b1 * m + (1 - b1) * g;
  v = b2 * v + (1 - b2) * g.cwiseProduct(g);
  const double c1 = 1 - std::pow(b1, t), c2 = 1 - std::pow(b2, t);
  x.array() -= lr * (m.array() / c1) / ((v.array() / c2).sqrt() + eps);
}

}  // namespace

namespace {

// Each class's samples shuffled with the seed's stream, validation_fraction of each to `val`, the
// rest to `train`; too_few_points when a class has none.
Status stratified_split(const TrainingSet& data, double validation_fraction, Rng& rng, std::vector<Index>& train,
                        std::vector<Index>& val) {
  for (int c = 0; c < K; ++c) {
    std::vector<Index> idx;
    for (std::size_t i = 0; i < data.labels.size(); ++i)
      if (static_cast<int>(data.labels[i]) == c) idx.push_back(static_cast<Index>(i));
    if (idx.empty()) return Status::too_few_points;
    for (std::size_t i = idx.size(); i > 1; --i) std::swap(idx[i - 1], idx[static_cast<std::size_t>(rng.next() % i)]);
    const auto nv = static_cast<std::size_t>(std::floor(validation_fraction * double(idx.size())));
    val.insert(val.end(), idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(nv));
    train.insert(train.end(), idx.begin() + static_cast<std::ptrdiff_t>(nv), idx.end());
  }
  return train.empty() ? Status::too_few_points : Status::ok;
}

// Standardisation from the training split; constant inputs are switched off (inv_std 0).
struct Standardisation {
  VecX mean, inv_std;
};

Standardisation standardisation(const TrainingSet& data, const std::vector<Index>& train, int D) {
  VecX mean = VecX::Zero(D), sd = VecX::Zero(D);
  for (const Index i : train)
    for (int d = 0; d < D; ++d) mean(d) += data.inputs[static_cast<std::size_t>(i)][static_cast<std::size_t>(d)];
  mean /= double(train.size());
  for (const Index i : train)
    for (int d = 0; d < D; ++d) {
      const double e = data.inputs[static_cast<std::size_t>(i)][static_cast<std::size_t>(d)] - mean(d);
      sd(d) += e * e;
    }
  VecX inv_std(D);
  for (int d = 0; d < D; ++d) {
    const double s = std::sqrt(sd(d) / double(train.size()));
    inv_std(d) = s > 1e-6 ? 1.0 / s : 0.0;
  }
  return {mean, inv_std};
}

// The standardised inputs of the samples `idx` (a column each) and their classes.
MatX standardised(const TrainingSet& data, const Standardisation& st, const std::vector<Index>& idx, int D,
                  std::vector<int>& y) {
  MatX Z(D, static_cast<Index>(idx.size()));
  y.resize(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const auto& x = data.inputs[static_cast<std::size_t>(idx[k])];
    for (int d = 0; d < D; ++d) Z(d, static_cast<Index>(k)) = (x[static_cast<std::size_t>(d)] - st.mean(d)) * st.inv_std(d);
    y[k] = static_cast<int>(data.labels[static_cast<std::size_t>(idx[k])]);
  }
  return Z;
}

// Xavier-uniform weights, zero biases.
Params xavier(int D, Rng& rng) {
  Params p{MatX(H, D), VecX::Zero(H), MatX(K, H), VecX::Zero(K)};
  const double a1 = std::sqrt(6.0 / (D + H)), a2 = std::sqrt(6.0 / (H + K));
  for (Index r = 0; r < H; ++r)
    for (Index c = 0; c < D; ++c) p.w1(r, c) = rng.uniform(-a1, a1);
  for (Index r = 0; r < K; ++r)
    for (Index c = 0; c < H; ++c) p.w2(r, c) = rng.uniform(-a2, a2);
  return p;
}

// Full-batch Adam from `p`; the weights of the epoch with the lowest validation loss (the last
// epoch's without a validation split), stopping `patience` epochs after it.
Params adam_training(Params p, const MatX& Ztr, const std::vector<int>& ytr, const MatX& Zva, const std::vector<int>& yva,
                     const VecX& cw, const TrainParams& params, const std::function<void(int, double)>& progress,
                     TrainReport& report) {
  Adam adam{zeros_like(p), zeros_like(p), 0};
  Params g = zeros_like(p), best = p;
  double best_val = std::numeric_limits<double>::infinity();
  int best_epoch = 0, epoch = 0;
  for (epoch = 1; epoch <= params.max_epochs; ++epoch) {
    const double l = loss(p, Ztr, ytr, cw, params.weight_decay, &g, nullptr);
    ++adam.t;
    adam_step(p.w1, adam.m.w1, adam.v.w1, g.w1, params.learning_rate, adam.t);
    adam_step(p.b1, adam.m.b1, adam.v.b1, g.b1, params.learning_rate, adam.t);
    adam_step(p.w2, adam.m.w2, adam.v.w2, g.w2, params.learning_rate, adam.t);
    adam_step(p.b2, adam.m.b2, adam.v.b2, g.b2, params.learning_rate, adam.t);
    if (progress && epoch % 100 == 0) progress(epoch, l);
    if (yva.empty()) {
      best = p;
      best_epoch = epoch;
      continue;
    }
    const double lv = loss(p, Zva, yva, cw, 0.0, nullptr, nullptr);
    if (lv < best_val) {
      best_val = lv;
      best = p;
      best_epoch = epoch;
    } else if (epoch - best_epoch >= params.patience) {
      break;
    }
  }
  report.epochs = std::min(epoch, params.max_epochs);
  report.best_epoch = best_epoch;
  return best;
}

MlpModel to_model(const Params& best, const Standardisation& st, DescriptorKind kind, const DescriptorSettings& settings,
                  int D) {
  MlpModel m;
  m.descriptor = kind;
  m.settings = settings;
  m.inputs = D;
  for (int d = 0; d < D; ++d) {
    m.mean(d) = static_cast<float>(st.mean(d));
    m.inv_std(d) = static_cast<float>(st.inv_std(d));
  }
  m.w1.leftCols(D) = best.w1.cast<float>();
  m.b1 = best.b1.cast<float>();
  m.w2 = best.w2.cast<float>();
  m.b2 = best.b2.cast<float>();
  return m;
}

}  // namespace

Status train_mlp(const TrainingSet& data, const DescriptorSettings& settings, const TrainParams& params,
                 MlpModel& out, TrainReport& report, const std::function<void(int, double)>& progress) {
  report = TrainReport{};
  const int D = descriptor_size(data.kind);
  if (data.inputs.size() != data.labels.size() || params.max_epochs < 1 || !(params.learning_rate > 0.0) ||
      !(params.weight_decay >= 0.0) || !(params.validation_fraction >= 0.0 && params.validation_fraction <= 0.9) ||
      params.patience < 1)
    return Status::invalid_argument;
  Rng rng(params.seed);  // the split's shuffle, then the initial weights
  std::vector<Index> train, val;
  if (const Status s = stratified_split(data, params.validation_fraction, rng, train, val); s != Status::ok) return s;
  const Standardisation st = standardisation(data, train, D);
  std::vector<int> ytr, yva;
  const MatX Ztr = standardised(data, st, train, D, ytr);
  const MatX Zva = standardised(data, st, val, D, yva);
  VecX cw = VecX::Zero(K);  // class weights: inverse frequency in the training split
  for (const int c : ytr) cw(c) += 1.0;
  for (int c = 0; c < K; ++c) cw(c) = double(ytr.size()) / (K * cw(c));

  const Params best = adam_training(xavier(D, rng), Ztr, ytr, Zva, yva, cw, params, progress, report);
  report.train_size = static_cast<Index>(train.size());
  report.validation_size = static_cast<Index>(val.size());
  report.train_loss = loss(best, Ztr, ytr, cw, 0.0, nullptr, &report.train_accuracy);
  if (!val.empty()) report.validation_loss = loss(best, Zva, yva, cw, 0.0, nullptr, &report.validation_accuracy);
  out = to_model(best, st, data.kind, settings, D);
  return Status::ok;
}

}  // namespace surfgrasp
