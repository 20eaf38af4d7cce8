#include "app/render/camera.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

namespace mojo::app {
namespace {

std::array<float, 16> toArray(const glm::mat4& m) {
  std::array<float, 16> a;
  std::copy(glm::value_ptr(m), glm::value_ptr(m) + 16, a.begin());
  return a;
}

glm::mat4 viewMatrix(const Camera& c) {
  const auto e = c.eye();
  // Straight down: keep "up" well defined.
  const glm::vec3 up = std::fabs(c.pitch_degrees) > 89.0f
                           ? glm::vec3(-std::sin(glm::radians(c.yaw_degrees)), 0.0f,
                                       -std::cos(glm::radians(c.yaw_degrees)))
                           : glm::vec3(0, 1, 0);
  return glm::lookAt(glm::vec3(e[0], e[1], e[2]), glm::vec3(c.target[0], c.target[1], c.target[2]),
                     up);
}

glm::mat4 projectionMatrix(const Camera& c, float aspect) {
  const float near = std::max(0.01f, c.distance * 0.02f), far = c.distance * 10.0f + 50.0f;
  // The lens shift moves the image after the projection (x_ndc += shift_x, y_ndc += shift_y).
  const glm::mat4 shift = glm::translate(glm::mat4(1.0f), glm::vec3(c.shift_x, c.shift_y, 0.0f));
  if (c.orthographic) {
    const float h = c.distance * std::tan(glm::radians(c.fov_degrees) / 2.0f);
    return shift * glm::ortho(-h * aspect, h * aspect, -h, h, -far, far);
  }
  return shift * glm::perspective(glm::radians(c.fov_degrees), aspect, near, far);
}

}  // namespace

engine::Status Camera::validate() const {
  for (float v : target) {
    if (!std::isfinite(v)) return engine::Error("camera.target: expected finite numbers");
  }
  if (!(distance > 0) || !std::isfinite(distance))
    return engine::Error("camera.distance: expected a distance > 0 (metres)");
  if (!(pitch_degrees >= -90 && pitch_degrees <= 90))
    return engine::Error("camera.pitch: expected -90 to 90 degrees");
  if (!(fov_degrees >= 5 && fov_degrees <= 120))
    return engine::Error("camera.fov: expected 5 to 120 degrees");
  if (!std::isfinite(yaw_degrees)) return engine::Error("camera.yaw: expected a number");
  return engine::Status();
}

std::array<float, 3> Camera::eye() const {
  const float yaw = glm::radians(yaw_degrees), pitch = glm::radians(pitch_degrees);
  return {target[0] + distance * std::cos(pitch) * std::sin(yaw),
          target[1] + distance * std::sin(pitch),
          target[2] + distance * std::cos(pitch) * std::cos(yaw)};
}

std::array<float, 16> Camera::view() const { return toArray(viewMatrix(*this)); }
std::array<float, 16> Camera::projection(float aspect) const {
  return toArray(projectionMatrix(*this, aspect));
}
std::array<float, 16> Camera::viewProjection(float aspect) const {
  return toArray(projectionMatrix(*this, aspect) * viewMatrix(*this));
}

Camera Camera::front(const Camera& c) {
  Camera r = c;
  r.yaw_degrees = 0, r.pitch_degrees = 0;
  return r;
}
Camera Camera::side(const Camera& c) {
  Camera r = c;
  r.yaw_degrees = 90, r.pitch_degrees = 0;
  return r;
}
Camera Camera::top(const Camera& c) {
  Camera r = c;
  r.yaw_degrees = 0, r.pitch_degrees = 90;
  return r;
}

void Camera::frame(const std::array<float, 3>& lo, const std::array<float, 3>& hi, float aspect) {
  float r2 = 0;
  for (int k = 0; k < 3; ++k) {
    target[k] = 0.5f * (lo[k] + hi[k]);
    r2 += 0.25f * (hi[k] - lo[k]) * (hi[k] - lo[k]);
  }
  // The box's bounding sphere (shrunk: boxes of bodies are mostly empty) fits the smaller view
  // extent.
  const float half = glm::radians(fov_degrees) / 2.0f;
  const float half_min = std::min(half, std::atan(std::tan(half) * std::max(aspect, 1e-3f)));
  const float r = std::max(0.3f, std::sqrt(r2));
  distance = 0.85f * r / std::sin(half_min);
}

std::string Camera::toJson() const {
  nlohmann::json j = {{"target", target},     {"yaw", yaw_degrees}, {"pitch", pitch_degrees},
                      {"distance", distance}, {"fov", fov_degrees}, {"orthographic", orthographic}};
  return j.dump();
}

engine::Expected<Camera> Camera::fromJson(const std::string& text) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return engine::Error("camera: expected a JSON object like " + Camera().toJson());
  Camera c;
  try {
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& k = it.key();
      if (k == "target") {
        if (!it->is_array() || it->size() != 3)
          return engine::Error("camera.target: expected [x, y, z] (metres)");
        for (int i = 0; i < 3; ++i) c.target[i] = (*it)[i].get<float>();
      } else if (k == "yaw") {
        c.yaw_degrees = it->get<float>();
      } else if (k == "pitch") {
        c.pitch_degrees = it->get<float>();
      } else if (k == "distance") {
        c.distance = it->get<float>();
      } else if (k == "fov") {
        c.fov_degrees = it->get<float>();
      } else if (k == "orthographic") {
        c.orthographic = it->get<bool>();
      } else {
        return engine::Error("camera: unknown field \"" + k +
                             "\" (known: target, yaw, pitch, distance, fov, orthographic)");
      }
    }
  } catch (const nlohmann::json::exception&) {
    return engine::Error("camera: a field has the wrong type (numbers; orthographic: true/false)");
  }
  if (auto st = c.validate(); !st.ok()) return st.error();
  return c;
}

}  // namespace mojo::app
