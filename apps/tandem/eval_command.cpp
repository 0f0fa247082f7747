#include <cstdio>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "json.hpp"
#include "tandem/dynamics/aba.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "tandem/dynamics/urdf.hpp"

namespace tandem::cli {
namespace {

// A line of stdin, at most 1 MiB long (a state is 4 nv numbers; /dev/zero has no line end).
bool read_line(std::istream& in, std::string& line, int line_no) {
  constexpr std::size_t kMaxLine = 1u << 20;
  line.clear();
  for (int c = in.get(); c != std::char_traits<char>::eof(); c = in.get()) {
    if (c == '\n') return true;
    if (line.size() == kMaxLine)
      throw Error("stdin line " + std::to_string(line_no) + ": longer than 1 MiB");
    line.push_back(static_cast<char>(c));
  }
  return !line.empty();
}

}  // namespace

int eval_command(const Args& args) {
  if (args.size() != 1) {
    std::cerr << "usage: tandem eval FILE.urdf < states\n";
    return 2;
  }
  const auto model = dynamics::build_model_from_urdf_file(args[0]);
  dynamics::Workspace ws(*model);
  const int n = model->nv();
  std::printf("{\"joints\":[");
  for (int i = 0; i < n; ++i) {
    if (i) std::putchar(',');
    json::string(stdout, model->joint(i).name);
  }
  std::printf("],\"frames\":[");
  for (size_t f = 0; f < model->frames().size(); ++f) {
    if (f) std::putchar(',');
    json::string(stdout, model->frames()[f].name);
  }
  std::printf("]}\n");

  Eigen::VectorXd q(n), qd(n), qdd(n), tau(n);
  std::string line;
  int line_no = 0;
  while (read_line(std::cin, line, ++line_no)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream in(line);
    const auto bad = [&] {
      return Error("stdin line " + std::to_string(line_no) + ": expected " + std::to_string(4 * n) +
                   " numbers (q qd qdd tau)");
    };
    for (Eigen::VectorXd* v : {&q, &qd, &qdd, &tau})
      for (int i = 0; i < n; ++i)
        if (!(in >> (*v)[i])) throw bad();
    if (!(in >> std::ws).eof()) throw bad();
    dynamics::forward_kinematics(*model, ws, q);
    std::printf("{\"frames\":[");
    for (int f = 0; f < static_cast<int>(model->frames().size()); ++f) {
      const dynamics::SE3 T = dynamics::frame_placement(*model, ws, f);
      std::printf(f ? ",{\"position\":" : "{\"position\":");
      json::vector(stdout, T.p);
      std::printf(",\"rotation\":");
      json::matrix(stdout, T.R);
      const std::pair<const char*, dynamics::ReferenceFrame> kinds[] = {
          {"jacobian_world", dynamics::ReferenceFrame::kWorld},
          {"jacobian_local", dynamics::ReferenceFrame::kLocal},
          {"jacobian_local_world_aligned", dynamics::ReferenceFrame::kLocalWorldAligned}};
      for (const auto& [key, rf] : kinds) {
        std::printf(",\"%s\":", key);
        json::matrix(stdout, dynamics::frame_jacobian(*model, ws, f, rf));
      }
      std::printf("}");
    }
    std::printf("],\"rnea\":");
    json::vector(stdout, dynamics::rnea(*model, ws, q, qd, qdd));
    std::printf(",\"aba\":");
    json::vector(stdout, dynamics::aba(*model, ws, q, qd, tau));
    std::printf(",\"crba\":");
    json::matrix(stdout, dynamics::crba(*model, ws, q));
    std::printf("}\n");
  }
  return 0;
}

}  // namespace tandem::cli
