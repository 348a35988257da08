// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Training of the MLP (classify/mlp.hpp): full-batch Adam on the class-weighted cross entropy
/// with L2 weight decay, Xavier initialisation from a seed, and early stopping on a stratified
/// validation split (the weights of the best validation loss are kept). Deterministic: the same
/// data, parameters and seed give the same weights, bit for bit, on one platform.

#include <functional>
#include <vector>

#include "surfgrasp/classify/mlp.hpp"

namespace surfgrasp {

/// Network inputs (network_input() of each descriptor) and their classes.
struct TrainingSet {
  DescriptorKind kind = DescriptorKind::grsd;
  std::vector<std::array<float, kMlpMaxInputs>> inputs;
  std::vector<PrimitiveClass> labels;
  void add(const Descriptor& d, PrimitiveClass c) {
    std::array<float, kMlpMaxInputs> x{};
    network_input(d, x.data());
    inputs.push_back(x);
    labels.push_back(c);
  }
};

struct TrainParams {
  std::uint64_t seed = 1;
  int max_epochs = 6000;
  double learning_rate = 0.01;
  double weight_decay = 1e-4;        ///< L2 on the weights (not the biases)
  double validation_fraction = 0.2;  ///< per class, in [0, 0.9]; 0: no early stopping
  int patience = 400;                ///< epochs without a better validation loss before stopping
};

struct TrainReport {
  int epochs = 0;       ///< epochs run
  int best_epoch = 0;   ///< epoch of the kept weights
  Index train_size = 0, validation_size = 0;
  double train_loss = 0, validation_loss = 0;          ///< at the kept weights
  double train_accuracy = 0, validation_accuracy = 0;  ///< at the kept weights
};

/// Train a model on `data` (descriptors computed with `settings`, recorded in the model).
/// `progress`, when given, is called every 100 epochs with (epoch, training loss).
/// @return ok; too_few_points when a class has no sample; invalid_argument for bad parameters.
Status train_mlp(const TrainingSet& data, const DescriptorSettings& settings, const TrainParams& params,
                 MlpModel& out, TrainReport& report,
                 const std::function<void(int, double)>& progress = nullptr);

}  // namespace surfgrasp
