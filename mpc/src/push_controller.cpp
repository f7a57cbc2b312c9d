#include "ferro/mpc/push_controller.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace ferro::mpc {

const Scene& requirePushableScene(const Scene& scene, const char* owner) {
  if (scene.objects.empty() || scene.objects.size() > static_cast<size_t>(kMaxObjects)) {
    throw std::invalid_argument(
        fmt::format("{}: the scene must hold 1 to {} objects (it has {})", owner, kMaxObjects, scene.objects.size()));
  }
  return scene;
}

double pushedObjectRadius(const Scene& scene, int object, const char* owner) {
  if (object < 0 || object >= static_cast<int>(scene.objects.size())) {
    throw std::invalid_argument(
        fmt::format("{}: object {} is not one of the scene's {}", owner, object, scene.objects.size()));
  }
  return 0.5 * scene.objects[static_cast<size_t>(object)].diameter_m;
}

}  // namespace ferro::mpc
