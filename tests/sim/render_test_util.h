// Helpers for renderer tests: an X server for VTK and hand-built scenes.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <chrono>
#include <thread>

#include "core/geometry.h"
#include "sim/scene.h"

namespace janus::testing_util {

// VTK on Debian needs an X server: when DISPLAY is unset (ctest run directly rather than
// under ./janus test or xvfb-run -a), start a private Xvfb for this test process; it is
// killed when the process exits.
inline pid_t& TestXvfbPid() {
  static pid_t pid = 0;
  return pid;
}
inline void KillTestXvfb() {
  if (TestXvfbPid() > 0) {
    kill(TestXvfbPid(), SIGTERM);
    waitpid(TestXvfbPid(), nullptr, 0);
    TestXvfbPid() = 0;
  }
}
inline void EnsureDisplay() {
  const char* d = std::getenv("DISPLAY");
  if (d && *d) return;
  for (int n = 150 + getpid() % 200; n < 400; ++n) {
    struct stat st;
    if (stat(("/tmp/.X" + std::to_string(n) + "-lock").c_str(), &st) == 0) continue;
    const std::string display = ":" + std::to_string(n);
    const pid_t pid = fork();
    if (pid == 0) {
      const int devnull = open("/dev/null", O_WRONLY);
      dup2(devnull, 1);
      dup2(devnull, 2);
      execlp("Xvfb", "Xvfb", display.c_str(), "-screen", "0", "1024x768x24", "-nolisten", "tcp",
             static_cast<char*>(nullptr));
      _exit(127);
    }
    if (pid < 0) return;
    const std::string sock = "/tmp/.X11-unix/X" + std::to_string(n);
    bool up = false;
    for (int i = 0; i < 100 && !up; ++i) {
      if (waitpid(pid, nullptr, WNOHANG) == pid) break;  // Exited: display taken, try the next.
      up = stat(sock.c_str(), &st) == 0;
      if (!up) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!up) {
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
      continue;
    }
    TestXvfbPid() = pid;
    std::atexit(KillTestXvfb);
    setenv("DISPLAY", display.c_str(), 1);
    return;
  }
}

// A camera pose at `eye` looking along world +x (camera x = world -y, camera y = world -z).
inline Pose LookAlongX(const Eigen::Vector3d& eye) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(1, 0, 0);
  Pose p;
  p.rotation = Eigen::Quaterniond(R);
  p.translation = eye;
  return p;
}

inline sim::SceneObject Box(int id, int class_id, const Eigen::Vector3d& centre,
                            const Eigen::Vector3d& size, const std::string& material) {
  sim::SceneObject o;
  o.instance_id = id;
  o.class_id = class_id;
  o.type = material;
  o.shape = sim::Shape::kBox;
  o.world_from_object.translation = centre;
  o.size = size;
  o.material = material;
  o.color = Eigen::Vector3d(0.6, 0.4, 0.3);
  o.texture_seed = 1000 + id;
  return o;
}

inline sim::SceneObject Ground(int id, int class_id, double half, const std::string& material) {
  sim::SceneObject o;
  o.instance_id = id;
  o.class_id = class_id;
  o.type = "road";
  o.shape = sim::Shape::kPolygon;
  o.polygon = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
  o.material = material;
  o.color = Eigen::Vector3d(0.3, 0.3, 0.3);
  o.texture_seed = 7 + id;
  return o;
}

}  // namespace janus::testing_util
