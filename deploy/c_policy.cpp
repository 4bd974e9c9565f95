// Shared-object policy (see c_policy.h): dlopen, the entry points by name, and one call of
// gear_policy_mean per observation column, clipped to [-1, 1] as gear's own agents are.
#include "deploy/c_policy.h"

#include <dlfcn.h>

#include <stdexcept>

#include "harness/observation.h"

namespace gear::deploy {
namespace {

using MeanFn = void (*)(const float*, float*);
using TextFn = const char* (*)();

struct Closer {
  void operator()(void* h) const { dlclose(h); }
};

class CPolicy final : public harness::Policy {
 public:
  CPolicy(std::unique_ptr<void, Closer> lib, MeanFn mean, std::string name)
      : lib_(std::move(lib)), mean_(mean), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  void act(const Eigen::Ref<const Eigen::MatrixXf>& obs,
           Eigen::Ref<Eigen::MatrixXf> action) const override {
    if (obs.rows() != harness::obs::kActorDim || action.rows() != harness::obs::kActionDim ||
        action.cols() != obs.cols())
      throw std::invalid_argument("CPolicy::act: observation or action shape mismatch");
    float o[harness::obs::kActorDim], a[harness::obs::kActionDim];
    for (Eigen::Index b = 0; b < obs.cols(); ++b) {
      for (int i = 0; i < harness::obs::kActorDim; ++i) o[i] = obs(i, b);
      mean_(o, a);
      for (int i = 0; i < harness::obs::kActionDim; ++i)
        action(i, b) = a[i] < -1.0f ? -1.0f : (a[i] > 1.0f ? 1.0f : a[i]);
    }
  }

 private:
  std::unique_ptr<void, Closer> lib_;
  MeanFn mean_;
  std::string name_;
};

}  // namespace

std::unique_ptr<harness::Policy> load_c_policy(const std::string& so_path, CPolicyInfo* info) {
  // a path without a slash would make dlopen search the library path instead of the file
  const std::string path = so_path.find('/') == std::string::npos ? "./" + so_path : so_path;
  std::unique_ptr<void, Closer> lib(dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL));
  if (!lib) throw std::runtime_error(so_path + ": cannot load the shared object: " + dlerror());
  const auto sym = [&](const char* name) {
    void* f = dlsym(lib.get(), name);
    if (!f)
      throw std::runtime_error(so_path + ": no " + name +
                               " (not built from gear export's gear_policy.c)");
    return f;
  };
  auto mean = reinterpret_cast<MeanFn>(sym("gear_policy_mean"));
  auto variant = reinterpret_cast<TextFn>(sym("gear_policy_variant"));
  auto sha = reinterpret_cast<TextFn>(sym("gear_policy_source_sha256"));
  CPolicyInfo i{variant(), sha()};
  if (info) *info = i;
  return std::make_unique<CPolicy>(std::move(lib), mean, i.variant + " (C export)");
}

}  // namespace gear::deploy
