// The actor as an ONNX model (IR version 8, opset 13, default domain only): input "obs"
// [batch, 27] float; outputs "mean" [batch, 4] (the network's mean in normalised action
// units, unclipped — what gear computes) and "ctbr" [batch, 4] (clipped to [-1, 1], then
// collective thrust in N and body rates in rad/s). The provenance and the layouts are model
// metadata properties (export_meta.h).
#pragma once
#include <string>

#include "deploy/export_meta.h"
#include "policies/graph.h"

namespace gear::deploy {

inline constexpr int kOnnxOpset = 13;
inline constexpr int kOnnxIrVersion = 8;

// the serialised ModelProto; throws std::invalid_argument on a graph that is not 27 → 4
std::string onnx_model(const policies::Graph& g, const ExportMeta& meta);

}  // namespace gear::deploy
