// C99 header writer (see c_export.h). Each graph node becomes one call of a small static
// helper on a slot of the work arena; slots are assigned first-fit in node order and freed
// after a value's last use, so the arena holds only what is live at once.
#include "deploy/c_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "harness/command.h"
#include "harness/observation.h"

namespace gear::deploy {
namespace {

using policies::Graph;
using policies::GraphNode;
using policies::GraphOp;
namespace obs = harness::obs;

// a float literal that reads back to the same float
std::string lit(float v) {
  if (!std::isfinite(v)) throw std::invalid_argument("c export: non-finite weight");
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

bool constant(const Eigen::VectorXf& v) {
  return v.size() > 0 && (v.array() == v(0)).all();
}

template <class Seq, class F>
void write_array(std::ostringstream& o, const char* type, const std::string& name, const Seq& v,
                 long long n, F fmt, long long& bytes, int elem_bytes) {
  o << "static const " << type << " " << name << "[" << n << "] = {";
  for (long long i = 0; i < n; ++i) {
    if (i % 8 == 0) o << "\n   ";
    o << " " << fmt(v[i]) << (i + 1 < n ? "," : "");
  }
  o << "\n};\n";
  bytes += n * elem_bytes;
}

// first-fit slots of the work arena (offsets in floats)
class Arena {
 public:
  long long take(long long n) {
    long long at = 0;
    for (const auto& [off, len] : live_) {
      if (off - at >= n) break;
      at = std::max(at, off + len);
    }
    live_.emplace(at, n);
    peak_ = std::max(peak_, at + n);
    return at;
  }
  void give(long long off) {
    if (live_.erase(off) != 1) throw std::logic_error("c export: arena slot freed twice");
  }
  long long peak() const { return peak_; }

 private:
  std::map<long long, long long> live_;  // offset -> length, in offset order
  long long peak_ = 0;
};

const char* unary_helper(GraphOp op) {
  switch (op) {
    case GraphOp::elu: return "gear_policy_elu_";
    case GraphOp::tanh: return "gear_policy_tanh_";
    case GraphOp::sigmoid: return "gear_policy_sigmoid_";
    case GraphOp::sqrt: return "gear_policy_sqrt_";
    default: throw std::logic_error("c export: not a unary op");
  }
}

// the static helpers, each written only when some node uses it (-Wunused-function)
std::string helpers(const std::set<std::string>& used) {
  std::ostringstream o;
  const auto has = [&](const char* n) { return used.count(n) > 0; };
  if (has("dense"))
    o << "/* acc + a b: fused (one rounding) where <math.h> says the target's fmaf is fast\n"
         "   (FP_FAST_FMAF, e.g. x86-64 with FMA, Cortex-M4F/M7), else a multiply and an add */\n"
         "#ifdef FP_FAST_FMAF\n"
         "#define GEAR_POLICY_MAC_(acc, a, b) fmaf((a), (b), (acc))\n"
         "#else\n"
         "#define GEAR_POLICY_MAC_(acc, a, b) ((acc) + (a) * (b))\n"
         "#endif\n"
         "/* y = W x + b, W column-major (out x in). Four columns per pass over y, each y[i]\n"
         "   still summed in column order (the same result, bit for bit, as one column at a\n"
         "   time), with a quarter of the loads and stores of y */\n"
         "static void gear_policy_dense_(const float *restrict w, const float *restrict b,\n"
         "                               const float *restrict x, int in, int out,\n"
         "                               float *restrict y) {\n"
         "  int i, j;\n"
         "  for (i = 0; i < out; ++i) y[i] = b[i];\n"
         "  for (j = 0; j + 3 < in; j += 4) {\n"
         "    const float x0 = x[j], x1 = x[j + 1], x2 = x[j + 2], x3 = x[j + 3];\n"
         "    const float *restrict w0 = w + (long)j * out;\n"
         "    const float *restrict w1 = w0 + out, *restrict w2 = w1 + out, *restrict w3 = w2 + out;\n"
         "    for (i = 0; i < out; ++i) {\n"
         "      float t = y[i];\n"
         "      t = GEAR_POLICY_MAC_(t, w0[i], x0);\n"
         "      t = GEAR_POLICY_MAC_(t, w1[i], x1);\n"
         "      t = GEAR_POLICY_MAC_(t, w2[i], x2);\n"
         "      t = GEAR_POLICY_MAC_(t, w3[i], x3);\n"
         "      y[i] = t;\n"
         "    }\n"
         "  }\n"
         "  for (; j < in; ++j) {\n"
         "    const float xj = x[j];\n"
         "    const float *restrict wj = w + (long)j * out;\n"
         "    for (i = 0; i < out; ++i) y[i] = GEAR_POLICY_MAC_(y[i], wj[i], xj);\n"
         "  }\n"
         "}\n";
  if (has("gather"))
    o << "static void gear_policy_gather_(const float *restrict x, const short *restrict index,\n"
         "                                int n, float *restrict y) {\n"
         "  int i;\n"
         "  for (i = 0; i < n; ++i) y[i] = x[index[i]];\n"
         "}\n";
  if (has("copy"))
    o << "static void gear_policy_copy_(const float *restrict x, int n, float *restrict y) {\n"
         "  int i;\n"
         "  for (i = 0; i < n; ++i) y[i] = x[i];\n"
         "}\n";
  if (has("affine"))
    o << "/* y = (x + offset) * scale */\n"
         "static void gear_policy_affine_(const float *restrict x, const float *restrict offset,\n"
         "                                const float *restrict scale, int n,\n"
         "                                float *restrict y) {\n"
         "  int i;\n"
         "  for (i = 0; i < n; ++i) y[i] = (x[i] + offset[i]) * scale[i];\n"
         "}\n";
  if (has("affine1"))
    o << "static void gear_policy_affine1_(const float *restrict x, float offset, float scale,\n"
         "                                 int n, float *restrict y) {\n"
         "  int i;\n"
         "  for (i = 0; i < n; ++i) y[i] = (x[i] + offset) * scale;\n"
         "}\n";
  if (has("elu") || has("tanh") || has("sigmoid"))
    o << "/* y = e^(s x) elementwise, without libm: s x = n ln2 + r with |r| <= ln2 / 2, e^r by\n"
         "   Cephes' degree-6 polynomial, 2^n written into the exponent bits (relative error\n"
         "   below 1e-7 on [-87, 88]). Three branch-free loops (clamp, polynomial, NaN), so each\n"
         "   vectorises where the target has SIMD; one fused loop, or a call of expf, keeps the\n"
         "   compilers we tried scalar. */\n"
         "/* the exponent-bit step needs a 32-bit int and IEEE binary32 floats: a target\n"
         "   without them fails to compile here instead of computing nonsense */\n"
         "typedef char gear_policy_needs_binary32_and_32_bit_int_[\n"
         "    (sizeof(int) == sizeof(float) && INT_MAX >= 2147483647 && FLT_RADIX == 2 &&\n"
         "     FLT_MANT_DIG == 24 && FLT_MAX_EXP == 128) ? 1 : -1];\n"
         "static void gear_policy_exp_(const float *restrict x, float s, int n,\n"
         "                             float *restrict y) {\n"
         "  int i;\n"
         "  /* into the normal range; a NaN goes to 88 here (so the conversion to int below\n"
         "     is defined) and comes back as NaN in the last loop */\n"
         "  for (i = 0; i < n; ++i) {\n"
         "    const float c = s * x[i] < 88.0f ? s * x[i] : 88.0f;\n"
         "    y[i] = c > -87.0f ? c : -87.0f;\n"
         "  }\n"
         "  for (i = 0; i < n; ++i) {\n"
         "    union { float f; int i; } two_k; /* C99: reading the other member reinterprets */\n"
         "    /* k = round(y log2 e): the sum is positive, so the conversion is a floor */\n"
         "    const int k = (int)(1.44269504089f * y[i] + 128.5f) - 128;\n"
         "    const float kf = (float)k;\n"
         "    const float r = (y[i] - 0.693359375f * kf) + 2.12194440e-4f * kf; /* ln 2 in two parts */\n"
         "    float p = 1.9875691500e-4f;\n"
         "    p = p * r + 1.3981999507e-3f;\n"
         "    p = p * r + 8.3334519073e-3f;\n"
         "    p = p * r + 4.1665795894e-2f;\n"
         "    p = p * r + 1.6666665459e-1f;\n"
         "    p = p * r + 5.0000001201e-1f;\n"
         "    two_k.i = (k + 127) << 23;\n"
         "    y[i] = (p * r * r + r + 1.0f) * two_k.f;\n"
         "  }\n"
         "  for (i = 0; i < n; ++i) y[i] = x[i] == x[i] ? y[i] : x[i];\n"
         "}\n";
  if (has("elu"))
    o << "static void gear_policy_elu_(const float *restrict x, int n, float *restrict y) {\n"
         "  int i;\n"
         "  gear_policy_exp_(x, 1.0f, n, y);\n"
         "  for (i = 0; i < n; ++i) y[i] = x[i] > 0.0f ? x[i] : y[i] - 1.0f;\n"
         "}\n";
  if (has("tanh"))
    o << "static void gear_policy_tanh_(const float *restrict x, int n, float *restrict y) {\n"
         "  int i;\n"
         "  /* through e^2x: glibc's tanhf costs about six expf calls */\n"
         "  gear_policy_exp_(x, 2.0f, n, y);\n"
         "  for (i = 0; i < n; ++i) y[i] = 1.0f - 2.0f / (y[i] + 1.0f);\n"
         "}\n";
  if (has("sigmoid"))
    o << "static void gear_policy_sigmoid_(const float *restrict x, int n, float *restrict y) {\n"
         "  int i;\n"
         "  gear_policy_exp_(x, -1.0f, n, y);\n"
         "  for (i = 0; i < n; ++i) y[i] = 1.0f / (1.0f + y[i]);\n"
         "}\n";
  if (has("sqrt"))
    o << "static void gear_policy_sqrt_(const float *restrict x, int n, float *restrict y) {\n"
         "  int i;\n"
         "  for (i = 0; i < n; ++i) y[i] = sqrtf(x[i]);\n"
         "}\n";
  if (has("add"))
    o << "static void gear_policy_add_(const float *restrict a, const float *restrict b, int n,\n"
         "                             float *restrict y) {\n"
         "  int i;\n"
         "  for (i = 0; i < n; ++i) y[i] = a[i] + b[i];\n"
         "}\n";
  if (has("mul"))
    o << "static void gear_policy_mul_(const float *restrict a, const float *restrict b, int n,\n"
         "                             float *restrict y) {\n"
         "  int i;\n"
         "  for (i = 0; i < n; ++i) y[i] = a[i] * b[i];\n"
         "}\n";
  if (has("mirror"))
    o << "static void gear_policy_mirror_(const float *restrict x, const float *restrict sign,\n"
         "                                int reflected, int n, float *restrict y) {\n"
         "  int i;\n"
         "  for (i = 0; i < n; ++i) y[i] = reflected ? x[i] * sign[i] : x[i];\n"
         "}\n";
  if (has("task"))
    o << "/* the active task: argmax of the one-hot (the first on ties) */\n"
         "static int gear_policy_task_(const float *obs) {\n"
         "  int k, best = 0;\n"
         "  for (k = 1; k < " << harness::kTaskCount << "; ++k)\n"
         "    if (obs[" << obs::kCmd << " + k] > obs[" << obs::kCmd << " + best]) best = k;\n"
         "  return best;\n"
         "}\n";
  if (has("reflected"))
    o << "/* reflection canonicalisation: a roll or rotate command with a negative scalar is\n"
         "   flown as its mirror image through the body x-z plane */\n"
         "static int gear_policy_reflected_(const float *obs) {\n"
         "  return (obs[" << obs::kCmd + static_cast<int>(harness::Task::roll) << "] > 0.5f || obs["
      << obs::kCmd + static_cast<int>(harness::Task::rotate) << "] > 0.5f) && obs["
      << obs::kCmdScalar << "] < 0.0f;\n"
         "}\n";
  return o.str();
}

}  // namespace

std::string c_source(const std::string& header_name) {
  return "/* Compiles the exported actor; see " + header_name +
         " for the interface. */\n#define GEAR_POLICY_IMPLEMENTATION\n#include \"" + header_name +
         "\"\n";
}

std::string c_header(const Graph& g, const ExportMeta& meta, CFootprint* footprint) {
  if (g.size(0) != obs::kActorDim || g.size(g.output()) != obs::kActionDim)
    throw std::invalid_argument("c export: the graph maps " + std::to_string(g.size(0)) + " to " +
                                std::to_string(g.size(g.output())) + " values, expected " +
                                std::to_string(obs::kActorDim) + " to " +
                                std::to_string(obs::kActionDim));
  const auto& nodes = g.nodes();
  const int N = static_cast<int>(nodes.size());
  // last use of every node; the output lives to the end
  std::vector<int> last(static_cast<size_t>(N), -1);
  for (int k = 0; k < N; ++k)
    for (int a : nodes[static_cast<size_t>(k)].args) last[static_cast<size_t>(a)] = k;
  last[static_cast<size_t>(g.output())] = N;

  std::ostringstream data, body;
  std::set<std::string> used;
  long long bytes = 0;
  Arena arena;
  std::vector<long long> slot(static_cast<size_t>(N), -1);
  const auto ref = [&](int a) -> std::string {
    return a == 0 ? "obs" : "work + " + std::to_string(slot[static_cast<size_t>(a)]);
  };
  const auto fl = [](float v) { return lit(v); };
  const auto in = [](int v) { return std::to_string(v); };
  for (int k = 1; k < N; ++k) {
    const GraphNode& n = nodes[static_cast<size_t>(k)];
    slot[static_cast<size_t>(k)] = arena.take(n.size);
    const std::string y = ref(k), id = std::to_string(k), sz = std::to_string(n.size);
    const std::string a0 = n.args.empty() ? "" : ref(n.args[0]);
    body << "  /* " << k << ": " << policies::graph_op_name(n.op) << " -> " << n.size << " */\n";
    switch (n.op) {
      case GraphOp::input: throw std::logic_error("c export: second input node");
      case GraphOp::gather: {
        const std::string name = "gear_policy_i" + id;
        if (g.size(n.args[0]) > 32767)
          throw std::invalid_argument("c export: gather source too large for short indices");
        write_array(data, "short", name, n.index, n.size, in, bytes, 2);
        body << "  gear_policy_gather_(" << a0 << ", " << name << ", " << sz << ", " << y << ");\n";
        used.insert("gather");
        break;
      }
      case GraphOp::concat: {
        long long off = 0;
        for (int a : n.args) {
          body << "  gear_policy_copy_(" << ref(a) << ", " << g.size(a) << ", " << y << " + " << off
               << ");\n";
          off += g.size(a);
        }
        used.insert("copy");
        break;
      }
      case GraphOp::dense: {
        const std::string w = "gear_policy_w" + id, b = "gear_policy_b" + id;
        // column-major, as gear_policy_dense_ reads it
        write_array(data, "float", w, n.w.data(), n.w.size(), fl, bytes, 4);
        write_array(data, "float", b, n.b.data(), n.b.size(), fl, bytes, 4);
        body << "  gear_policy_dense_(" << w << ", " << b << ", " << a0 << ", " << n.w.cols() << ", "
             << sz << ", " << y << ");\n";
        used.insert("dense");
        break;
      }
      case GraphOp::affine:
        if (constant(n.offset) && constant(n.scale)) {
          body << "  gear_policy_affine1_(" << a0 << ", " << lit(n.offset(0)) << ", "
               << lit(n.scale(0)) << ", " << sz << ", " << y << ");\n";
          used.insert("affine1");
        } else {
          const std::string o = "gear_policy_o" + id, s = "gear_policy_s" + id;
          write_array(data, "float", o, n.offset.data(), n.size, fl, bytes, 4);
          write_array(data, "float", s, n.scale.data(), n.size, fl, bytes, 4);
          body << "  gear_policy_affine_(" << a0 << ", " << o << ", " << s << ", " << sz << ", "
               << y << ");\n";
          used.insert("affine");
        }
        break;
      case GraphOp::elu:
      case GraphOp::tanh:
      case GraphOp::sigmoid:
      case GraphOp::sqrt:
        body << "  " << unary_helper(n.op) << "(" << a0 << ", " << sz << ", " << y << ");\n";
        used.insert(policies::graph_op_name(n.op));
        break;
      case GraphOp::add:
      case GraphOp::mul:
        body << "  gear_policy_" << policies::graph_op_name(n.op) << "_(" << a0 << ", "
             << ref(n.args[1]) << ", " << sz << ", " << y << ");\n";
        used.insert(policies::graph_op_name(n.op));
        break;
      case GraphOp::select_task:
        body << "  gear_policy_copy_(";
        for (size_t t = 0; t + 1 < n.args.size(); ++t)
          body << "task == " << t << " ? " << ref(n.args[t]) << " : ";
        body << ref(n.args.back()) << ", " << sz << ", " << y << ");\n";
        used.insert("copy");
        used.insert("task");
        break;
      case GraphOp::mirror: {
        const std::string s = "gear_policy_s" + id;
        write_array(data, "float", s, n.scale.data(), n.size, fl, bytes, 4);
        body << "  gear_policy_mirror_(" << a0 << ", " << s << ", reflected, " << sz << ", " << y
             << ");\n";
        used.insert("mirror");
        used.insert("reflected");
        break;
      }
    }
    for (int a : n.args)
      if (a != 0 && last[static_cast<size_t>(a)] == k && slot[static_cast<size_t>(a)] >= 0) {
        arena.give(slot[static_cast<size_t>(a)]);
        slot[static_cast<size_t>(a)] = -1;  // dead: nothing refers to it any more
      }
  }
  const std::string out = "(work + " + std::to_string(slot[static_cast<size_t>(g.output())]) + ")";
  const long long work = std::max<long long>(arena.peak(), 1);

  std::ostringstream h;
  h << "/* gear_policy.h: the " << meta.variant << " actor of gear, exported by `gear export`.\n"
    << " *\n"
    << " * source policy  " << meta.policy_file << "\n"
    << " * sha256         " << meta.policy_sha256 << "\n"
    << " * gear revision  " << meta.git_revision << "\n"
    << " * airframe       " << meta.airframe << " (action scaling below)\n"
    << " *\n"
    << " * Call gear_policy_act() at " << meta.rate_hz << " Hz with the state estimate as below; it\n"
    << " * returns collective thrust and body rates for the flight controller's rate loop (the\n"
    << " * motor mixing is the controller's). C99, needs only <math.h> (link -lm) and the\n"
    << " * freestanding <float.h> and <limits.h>; no heap, no mutable globals, reentrant;\n"
    << " * " << work * 4 << " bytes of stack, " << bytes
    << " bytes of constant data.\n"
    << " * In exactly one .c file: #define GEAR_POLICY_IMPLEMENTATION, then #include this file.\n"
    << " *\n";
  std::istringstream od(observation_doc()), ad(action_doc());
  for (std::string line; std::getline(od, line);) h << " * " << line << "\n";
  h << " *\n";
  for (std::string line; std::getline(ad, line);) h << " * " << line << "\n";
  h << " */\n"
    << "#ifndef GEAR_POLICY_H\n#define GEAR_POLICY_H\n\n"
    << "#define GEAR_POLICY_OBS_DIM " << obs::kActorDim << "\n"
    << "#define GEAR_POLICY_ACTION_DIM " << obs::kActionDim << "\n"
    << "#define GEAR_POLICY_RATE_HZ " << meta.rate_hz << "\n"
    << "#define GEAR_POLICY_F_MAX_TOTAL_N " << lit(static_cast<float>(meta.f_max_total_n)) << "\n"
    << "#define GEAR_POLICY_OMEGA_MAX_RAD_S " << lit(static_cast<float>(meta.omega_max_rad_s))
    << "\n"
    << "#define GEAR_POLICY_WEIGHT_BYTES " << bytes << "\n"
    << "#define GEAR_POLICY_WORK_FLOATS " << work << "\n\n"
    << "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
    << "/* the network's mean in normalised action units, not clipped (what gear computes) */\n"
    << "void gear_policy_mean(const float obs[GEAR_POLICY_OBS_DIM],\n"
    << "                      float mean[GEAR_POLICY_ACTION_DIM]);\n"
    << "/* the command to fly: the mean clipped to [-1, 1] and scaled to\n"
    << "   ctbr = {collective thrust (N), body rate x, y, z (rad/s)}; *normalised, when not\n"
    << "   NULL, receives the clipped action (the next call's obs[18..21]) */\n"
    << "void gear_policy_act(const float obs[GEAR_POLICY_OBS_DIM],\n"
    << "                     float ctbr[GEAR_POLICY_ACTION_DIM],\n"
    << "                     float normalised[GEAR_POLICY_ACTION_DIM]);\n"
    << "/* provenance: the variant, and the SHA-256 of the policy file it was exported from */\n"
    << "const char *gear_policy_variant(void);\n"
    << "const char *gear_policy_source_sha256(void);\n\n"
    << "#ifdef __cplusplus\n}\n#endif\n#endif /* GEAR_POLICY_H */\n\n"
    << "#ifdef GEAR_POLICY_IMPLEMENTATION\n#include <float.h>\n#include <limits.h>\n#include <math.h>\n\n"
    << data.str() << "\n"
    << helpers(used) << "\n"
    << "void gear_policy_mean(const float obs[GEAR_POLICY_OBS_DIM],\n"
    << "                      float mean[GEAR_POLICY_ACTION_DIM]) {\n"
    << "  float work[GEAR_POLICY_WORK_FLOATS];\n"
    << "  int i;\n";
  if (used.count("task")) h << "  const int task = gear_policy_task_(obs);\n";
  if (used.count("reflected")) h << "  const int reflected = gear_policy_reflected_(obs);\n";
  h << body.str()
    << "  for (i = 0; i < GEAR_POLICY_ACTION_DIM; ++i) mean[i] = " << out << "[i];\n"
    << "}\n\n"
    << "void gear_policy_act(const float obs[GEAR_POLICY_OBS_DIM],\n"
    << "                     float ctbr[GEAR_POLICY_ACTION_DIM],\n"
    << "                     float normalised[GEAR_POLICY_ACTION_DIM]) {\n"
    << "  float a[GEAR_POLICY_ACTION_DIM];\n"
    << "  int i;\n"
    << "  gear_policy_mean(obs, a);\n"
    << "  for (i = 0; i < GEAR_POLICY_ACTION_DIM; ++i)\n"
    << "    a[i] = a[i] < -1.0f ? -1.0f : (a[i] > 1.0f ? 1.0f : a[i]);\n"
    << "  ctbr[0] = 0.5f * (a[0] + 1.0f) * GEAR_POLICY_F_MAX_TOTAL_N;\n"
    << "  for (i = 1; i < GEAR_POLICY_ACTION_DIM; ++i) ctbr[i] = a[i] * GEAR_POLICY_OMEGA_MAX_RAD_S;\n"
    << "  if (normalised)\n"
    << "    for (i = 0; i < GEAR_POLICY_ACTION_DIM; ++i) normalised[i] = a[i];\n"
    << "}\n\n"
    << "const char *gear_policy_variant(void) { return \"" << meta.variant << "\"; }\n"
    << "const char *gear_policy_source_sha256(void) { return \"" << meta.policy_sha256
    << "\"; }\n"
    << "#endif /* GEAR_POLICY_IMPLEMENTATION */\n";
  if (footprint) *footprint = {bytes, work};
  return h.str();
}

}  // namespace gear::deploy
