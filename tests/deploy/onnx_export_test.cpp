// Tests of deploy/onnx_export.cpp: the model passes the ONNX checker (Debian's
// python3-onnx) and a real ONNX runtime (onnxruntime-node, installed by
// scripts/install-deps into .deps/) reproduces the agent's act_mean on 10,000 recorded
// observations (≤ 1e-5) and the CTBR scaling, for the same agents as the C export.
#include "deploy/onnx_export.h"

#include "deploy/graph_simplify.h"

#include <gtest/gtest.h>

#include <iostream>

#include "harness/observation.h"
#include "tests/deploy/export_test_util.h"

namespace gear::deploy {
namespace {

namespace obs = harness::obs;

const std::string kRuntime = std::string(GEAR_SOURCE_DIR) + "/.deps/node_modules/onnxruntime-node";

// node run.js RUNTIME MODEL OBS MEAN CTBR: float32 files, row-major [N, 27] and [N, 4]
const char* kRunner = R"(const ort = require(process.argv[2]);
const fs = require('fs');
(async () => {
  const s = await ort.InferenceSession.create(process.argv[3]);
  const b = fs.readFileSync(process.argv[4]);
  const n = b.length / (4 * 27);
  const x = new Float32Array(b.buffer.slice(b.byteOffset, b.byteOffset + b.length));
  const r = await s.run({obs: new ort.Tensor('float32', x, [n, 27])});
  fs.writeFileSync(process.argv[5], Buffer.from(r.mean.data.buffer));
  fs.writeFileSync(process.argv[6], Buffer.from(r.ctbr.data.buffer));
})().catch(e => { console.error(e); process.exit(1); });
)";

const char* kChecker = R"(import sys, onnx
m = onnx.load(sys.argv[1])
onnx.checker.check_model(m, full_check=True)
props = {p.key: p.value for p in m.metadata_props}
assert m.opset_import[0].version >= 13, m.opset_import
assert [i.name for i in m.graph.input] == ['obs'], m.graph.input
assert [o.name for o in m.graph.output] == ['mean', 'ctbr'], m.graph.output
print(props['variant'], props['policy_sha256'], props['git_revision'])
)";

TEST(OnnxExport, CheckerAcceptsAndOnnxRuntimeReproducesTheAgent) {
  ASSERT_TRUE(fs::exists(kRuntime)) << kRuntime << " missing: run scripts/install-deps";
  const Eigen::MatrixXf& o = recorded_observations();
  const fs::path common = scratch_dir("onnx");
  std::ofstream(common / "run.js") << kRunner;
  std::ofstream(common / "check.py") << kChecker;
  write_floats(common / "obs.bin", o);
  for (auto& c : export_cases()) {
    SCOPED_TRACE(c.name);
    const ExportMeta meta = test_meta(*c.agent);
    const fs::path model = common / (c.name + ".onnx");
    std::ofstream(model, std::ios::binary) << onnx_model(simplify(c.agent->actor_graph()), meta);  // as gear export
    std::string log;
    ASSERT_EQ(shell("/usr/bin/python3 " + (common / "check.py").string() + " " + model.string(), &log), 0)
        << log;
    EXPECT_NE(log.find(c.agent->variant() + " " + meta.policy_sha256 + " test"), std::string::npos) << log;
    const std::string m = (common / "mean.bin").string(), t = (common / "ctbr.bin").string();
    ASSERT_EQ(shell("node " + (common / "run.js").string() + " " + kRuntime + " " + model.string() +
                        " " + (common / "obs.bin").string() + " " + m + " " + t,
                    &log),
              0)
        << log;
    const Eigen::MatrixXf got = read_floats(m, obs::kActionDim, static_cast<int>(o.cols()));
    const Eigen::MatrixXf ctbr = read_floats(t, obs::kActionDim, static_cast<int>(o.cols()));
    Eigen::MatrixXf want(obs::kActionDim, o.cols());
    c.agent->act_mean(o, want);
    EXPECT_LE((got - want).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_GT(want.cwiseAbs().maxCoeff(), 1e-2f);
    std::cout << c.name << ": max |onnxruntime - gear| = " << (got - want).cwiseAbs().maxCoeff() << "\n";
    const Eigen::MatrixXf a = want.cwiseMax(-1.0f).cwiseMin(1.0f);
    Eigen::MatrixXf phys(obs::kActionDim, o.cols());
    phys.row(0) = (a.row(0).array() + 1) * static_cast<float>(0.5 * meta.f_max_total_n);
    phys.bottomRows(3) = a.bottomRows(3) * static_cast<float>(meta.omega_max_rad_s);
    EXPECT_LE((ctbr - phys).cwiseAbs().maxCoeff(), 1e-3f);
  }
  fs::remove_all(common);
}

TEST(OnnxExport, RefusesAWrongShape) {
  policies::Graph g(obs::kActorDim);
  g.rows(0, 0, 3);
  EXPECT_THROW(onnx_model(g, ExportMeta{}), std::invalid_argument);
}

}  // namespace
}  // namespace gear::deploy
