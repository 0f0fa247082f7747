#include "tandem/dynamics/urdf.hpp"

#include <console_bridge/console.h>

#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/read_file.hpp"

namespace tandem::dynamics {
namespace {

// TinyXML, which urdfdom parses with, recurses once per nested element (and again when it frees
// the document), so deeply nested elements overflow the stack; and urdfdom frees a chain of links
// recursively. This pass reads the XML first, without recursion, and refuses what nests deeper
// than kMaxXmlDepth or holds more than kMaxUrdfLinks links; what urdfdom is then given is the
// elements, attributes, text and CDATA of the file as they are, without comments, processing
// instructions and the declaration (a canonical UTF-8 one in its place), so that TinyXML reads
// exactly the structure checked here.
class PlainXml {
 public:
  PlainXml(const std::string& xml, const std::string& source) : xml_(xml), source_(source) {}

  std::string run() {
    out_.reserve(xml_.size() + 64);
    out_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    if (xml_.compare(0, 3, "\xEF\xBB\xBF") == 0) i_ = 3;  // the byte order mark
    while (i_ < xml_.size()) {
      if (xml_[i_] != '<')
        text();
      else if (starts("<!--"))
        i_ = find("-->", i_ + 4, "an unterminated comment") + 3;
      else if (starts("<![CDATA["))
        cdata();
      else if (starts("<?"))
        instruction();
      else if (starts("<!"))
        fail("a document type declaration (<!DOCTYPE>, <!ENTITY>) is not supported");
      else if (starts("</"))
        end_tag();
      else
        start_tag();
    }
    if (!open_.empty()) fail("<" + open_.back() + "> is not closed");
    if (!seen_root_) fail("no root element");
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    long line = 1;
    for (std::size_t k = 0; k < i_ && k < xml_.size(); ++k) line += xml_[k] == '\n';
    throw Error(source_ + ": not a valid URDF: " + what + " (line " + std::to_string(line) + ")");
  }
  bool starts(const char* s) const { return xml_.compare(i_, std::strlen(s), s) == 0; }
  std::size_t find(const char* s, std::size_t from, const char* missing) const {
    const std::size_t k = xml_.find(s, from);
    if (k == std::string::npos) fail(missing);
    return k;
  }
  static bool space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  static bool name_start(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
  }
  static bool name_char(char c) {
    return name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '.' || c == ':';
  }
  void skip_space() {
    while (i_ < xml_.size() && space(xml_[i_])) ++i_;
  }
  std::string name(const char* what) {
    const std::size_t from = i_;
    if (i_ < xml_.size() && name_start(xml_[i_]))
      while (i_ < xml_.size() && name_char(xml_[i_])) ++i_;
    if (i_ == from) fail(std::string("expected ") + what);
    return xml_.substr(from, i_ - from);
  }
  // One character of text or of an attribute value: UTF-8 (TinyXML steps over a multi-byte
  // character whole), no control characters but tab and line ends.
  void character() {
    const auto c = static_cast<unsigned char>(xml_[i_]);
    int more = c < 0x80                 ? 0
               : c >= 0xC2 && c <= 0xDF ? 1
               : c >= 0xE0 && c <= 0xEF ? 2
               : c >= 0xF0 && c <= 0xF4 ? 3
                                        : -1;
    if (c < 0x20 && !space(xml_[i_])) more = -1;
    for (int k = 1; k <= more; ++k)
      if (i_ + k >= xml_.size() || (static_cast<unsigned char>(xml_[i_ + k]) & 0xC0) != 0x80)
        more = -1;
    if (more < 0) fail("a control character or a byte that is not UTF-8 (binary data?)");
    i_ += 1 + static_cast<std::size_t>(more);
  }
  void text() {
    const std::size_t from = i_;
    bool blank = true;
    while (i_ < xml_.size() && xml_[i_] != '<') {
      blank &= space(xml_[i_]);
      character();
    }
    if (open_.empty() && !blank) {
      i_ = from;
      fail("text outside the root element");
    }
    out_.append(xml_, from, i_ - from);
  }
  void cdata() {
    if (open_.empty()) fail("CDATA outside the root element");
    const std::size_t from = i_, end = find("]]>", i_ + 9, "an unterminated CDATA section") + 3;
    for (i_ += 9; i_ < end - 3;) character();
    i_ = end;
    out_.append(xml_, from, end - from);
  }
  void instruction() {
    if (seen_root_) fail("a processing instruction after the root element's start");
    const std::size_t end = find("?>", i_ + 2, "an unterminated processing instruction");
    for (std::size_t k = i_ + 2; k < end; ++k)
      if (xml_[k] == '<' || xml_[k] == '>') fail("'<' or '>' in a processing instruction");
    i_ = end + 2;
  }
  void end_tag() {
    i_ += 2;
    const std::string n = name("an element name after '</'");
    if (open_.empty() || n != open_.back())
      fail("</" + n + "> closes " + (open_.empty() ? "nothing" : "<" + open_.back() + ">"));
    skip_space();
    if (i_ >= xml_.size() || xml_[i_] != '>') fail("expected '>' to end </" + n + ">");
    ++i_;
    open_.pop_back();
    out_ += "</" + n + ">";
  }
  void start_tag() {
    ++i_;
    const std::string n = name("an element name after '<'");
    if (open_.empty() && seen_root_) fail("a second root element <" + n + ">");
    if (open_.size() == 1 && n == "link" && ++links_ > kMaxUrdfLinks)
      fail("more than " + std::to_string(kMaxUrdfLinks) + " links");
    seen_root_ = true;
    out_ += "<" + n;
    for (;;) {
      const std::size_t before = i_;
      skip_space();
      if (starts("/>")) {
        i_ += 2;
        out_ += "/>";
        return;
      }
      if (starts(">")) {
        ++i_;
        out_ += ">";
        open_.push_back(n);
        if (open_.size() > static_cast<std::size_t>(kMaxXmlDepth))
          fail("elements nested deeper than " + std::to_string(kMaxXmlDepth));
        return;
      }
      if (i_ == before || i_ >= xml_.size()) fail("a malformed tag <" + n + ">");
      const std::string attribute = name("an attribute name");
      skip_space();
      if (!starts("=")) fail("expected '=' after attribute '" + attribute + "' of <" + n + ">");
      ++i_;
      skip_space();
      const char quote = i_ < xml_.size() ? xml_[i_] : '\0';
      if (quote != '"' && quote != '\'')
        fail("the value of attribute '" + attribute + "' of <" + n + "> is not quoted");
      const std::size_t from = ++i_;
      while (i_ < xml_.size() && xml_[i_] != quote) {
        if (xml_[i_] == '<') fail("'<' in attribute '" + attribute + "' of <" + n + ">");
        character();
      }
      if (i_ >= xml_.size()) fail("an unterminated value of attribute '" + attribute + "'");
      out_ += " " + attribute + "=" + quote;
      out_.append(xml_, from, i_ - from);
      out_ += quote;
      ++i_;
    }
  }

  const std::string& xml_;
  const std::string& source_;
  std::string out_;
  std::size_t i_ = 0;
  std::vector<std::string> open_;
  bool seen_root_ = false;
  int links_ = 0;
};

// urdfdom reports why it rejects a file only through console_bridge; collect those lines so the
// exception can say it instead of leaving it on stderr. An error it logs is a refusal even when it
// returns a model: urdfdom 3.0 keeps a link whose <inertial> it could not read ("nan", "abc") with
// a mass of 0.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN)
      lines += (lines.empty() ? "" : "; ") + text;
    errors |= level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR;
  }
  std::string lines;
  bool errors = false;
};

// urdfdom's links hold their children by shared_ptr: a cycle of links would never be freed, and
// freeing a long chain recurses once per link. Cut them before the model is freed.
void cut_child_links(urdf::ModelInterface& model) {
  for (auto& entry : model.links_) entry.second->child_links.clear();
}

class CutChildLinks {
 public:
  explicit CutChildLinks(urdf::ModelInterface& model) : model_(model) {}
  ~CutChildLinks() { cut_child_links(model_); }
  CutChildLinks(const CutChildLinks&) = delete;
  CutChildLinks& operator=(const CutChildLinks&) = delete;

 private:
  urdf::ModelInterface& model_;
};

urdf::ModelInterfaceSharedPtr parse_collecting_errors(const std::string& xml,
                                                      const std::string& source) {
  const std::string plain = PlainXml(xml, source).run();
  static std::mutex mutex;  // console_bridge's handler is process-global
  std::lock_guard<std::mutex> lock(mutex);
  CollectingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr urdf_model;
  try {
    urdf_model = urdf::parseURDF(plain);
  } catch (const std::exception& e) {
    handler.lines += (handler.lines.empty() ? "" : "; ") + std::string(e.what());
    handler.errors = true;
  }
  console_bridge::restorePreviousOutputHandler();
  if (!urdf_model || handler.errors) {
    if (urdf_model) cut_child_links(*urdf_model);
    throw Error(source + ": not a valid URDF" +
                (handler.lines.empty() ? std::string() : ": " + handler.lines));
  }
  return urdf_model;
}

SE3 to_se3(const urdf::Pose& pose) {
  SE3 T;
  T.p = {pose.position.x, pose.position.y, pose.position.z};
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  if (q.norm() < 1e-12) q = Eigen::Quaterniond::Identity();
  T.R = q.normalized().toRotationMatrix();
  return T;
}

bool finite(const urdf::Pose& pose) {
  return std::isfinite(pose.position.x) && std::isfinite(pose.position.y) &&
         std::isfinite(pose.position.z) && std::isfinite(pose.rotation.x) &&
         std::isfinite(pose.rotation.y) && std::isfinite(pose.rotation.z) &&
         std::isfinite(pose.rotation.w);
}

constexpr double kInertiaTolerance = 1e-6;  // kg m^2

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class Builder {
 public:
  Builder(const urdf::ModelInterface& urdf_model, std::string source)
      : urdf_(urdf_model), source_(std::move(source)) {}

  std::shared_ptr<const Model> build() {
    const auto root = urdf_.getRoot();
    if (!root) throw Error(source_ + ": URDF has no root link");
    check_tree(*root);
    // The root is fixed to the world (Tandem models have no floating base); its frame and those
    // fixed to it are world frames. Depth first, without recursion (a chain of thousands of links
    // is as deep): the joints still to add, the next on top, each with the body it hangs from.
    visit(*root, -1, SE3::identity());
    while (!pending_.empty()) {
      const Pending p = pending_.back();
      pending_.pop_back();
      add_joint(*p.joint, p.body, p.T);
    }
    return std::make_shared<const Model>(urdf_.getName(), source_, std::move(joints_),
                                         std::move(inertias_), std::move(frames_));
  }

 private:
  // A tree: every link but the root the child of exactly one joint, and reached from the root.
  // urdfdom accepts a link that is the child of two joints (and with it a cycle below the root)
  // and links that hang from a cycle of their own apart from the root.
  void check_tree(const urdf::Link& root) const {
    std::map<std::string, std::string> parent_joint;
    for (const auto& [name, joint] : urdf_.joints_) {
      const auto [it, first] = parent_joint.emplace(joint->child_link_name, name);
      if (!first)
        throw Error(source_ + ": link '" + joint->child_link_name + "' is the child of joints '" +
                    it->second + "' and '" + name + "' (a link has one parent; a cycle?)");
    }
    if (parent_joint.count(root.name)) throw Error(source_ + ": the root link has a parent");
    std::set<const urdf::Link*> reached{&root};
    std::vector<const urdf::Link*> stack{&root};
    while (!stack.empty()) {
      const urdf::Link* link = stack.back();
      stack.pop_back();
      for (const auto& child : link->child_links)
        if (reached.insert(child.get()).second) stack.push_back(child.get());
    }
    if (reached.size() != urdf_.links_.size()) {
      std::string apart;
      int listed = 0;
      for (const auto& [name, link] : urdf_.links_)
        if (!reached.count(link.get()) && listed++ < 3) apart += " '" + name + "'";
      throw Error(source_ + ": " + std::to_string(urdf_.links_.size() - reached.size()) +
                  " links are not connected to the root link '" + root.name +
                  "' (joints in a cycle apart from it?):" + apart + (listed > 3 ? " ..." : ""));
    }
  }

  void check_inertial(const urdf::Link& link) const {
    const auto& in = *link.inertial;
    const std::string where = source_ + ": link '" + link.name + "': ";
    if (!std::isfinite(in.mass) || in.mass < 0.0)
      throw Error(where + "mass = " + num(in.mass) + ", expected a finite value >= 0");
    if (!finite(in.origin)) throw Error(where + "the inertial origin is not finite");
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (!I.allFinite()) throw Error(where + "inertia has a non-finite entry");
    if (in.mass == 0.0) {
      if (I.norm() != 0.0) throw Error(where + "zero mass but non-zero inertia");
      return;
    }
    // Point masses (zero inertia) are valid, and real URDFs print inertias with a few digits, so
    // a principal moment may be a rounding error below zero: allow kInertiaTolerance.
    const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    if (e.minCoeff() < -kInertiaTolerance)
      throw Error(where + "inertia is not positive definite (smallest principal moment " +
                  num(e.minCoeff()) + " kg m^2)");
    if (e[0] + e[1] < e[2] - kInertiaTolerance || e[0] + e[2] < e[1] - kInertiaTolerance ||
        e[1] + e[2] < e[0] - kInertiaTolerance)
      throw Error(where + "principal moments " + num(e[0]) + ", " + num(e[1]) + ", " + num(e[2]) +
                  " kg m^2 violate the triangle inequality");
  }

  Inertia inertia_of(const urdf::Link& link) const {
    if (!link.inertial) return {};
    check_inertial(link);
    const auto& in = *link.inertial;
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const SE3 T = to_se3(in.origin);  // link frame -> inertial frame
    return {in.mass, T.p, T.R * I * T.R.transpose()};
  }

  // Visits `link`, rigidly attached to `body` with body frame -> link frame `T`: its frame and
  // inertia now, its child joints onto the pending stack (the first on top, so that it and its
  // subtree come before the next).
  void visit(const urdf::Link& link, int body, const SE3& T) {
    frames_.push_back({link.name, body, T});
    // Fixed to the world, the inertia never enters the dynamics, so it is not checked either.
    if (body >= 0) {
      const Inertia I = inertia_of(link);
      if (I.mass > 0.0) {
        auto& acc = inertias_[static_cast<size_t>(body)];
        acc = acc + I.transformed(T);
      }
    }
    for (auto j = link.child_joints.rbegin(); j != link.child_joints.rend(); ++j)
      pending_.push_back({j->get(), body, T});
  }

  int push_joint(Joint j) {
    if (joints_.size() >= static_cast<std::size_t>(kMaxUrdfDofs))
      throw Error(source_ + ": more than " + std::to_string(kMaxUrdfDofs) +
                  " degrees of freedom (joint '" + j.name + "')");
    joints_.push_back(std::move(j));
    inertias_.emplace_back();
    return static_cast<int>(joints_.size()) - 1;
  }

  // Velocity and effort limits: finite and >= 0 (a joint may have none: unbounded).
  void velocity_and_effort(const urdf::Joint& uj, const std::string& where, Joint& j) const {
    if (!uj.limits) return;
    const double v = uj.limits->velocity, e = uj.limits->effort;
    if (!std::isfinite(v) || v < 0.0 || !std::isfinite(e) || e < 0.0)
      throw Error(where + "limit velocity = " + num(v) + ", effort = " + num(e) +
                  ", expected finite values >= 0");
    j.velocity_limit = v;
    j.effort_limit = e;
  }

  void add_joint(const urdf::Joint& uj, int body, const SE3& T_body_link) {
    const std::string where = source_ + ": joint '" + uj.name + "': ";
    const auto child = urdf_.getLink(uj.child_link_name);
    if (!child) throw Error(where + "child link '" + uj.child_link_name + "' not found");
    if (uj.mimic) throw Error(where + "mimic joints are not supported");
    if (!finite(uj.parent_to_joint_origin_transform))
      throw Error(where + "the origin is not finite");
    const SE3 placement = T_body_link * to_se3(uj.parent_to_joint_origin_transform);
    Eigen::Vector3d axis(uj.axis.x, uj.axis.y, uj.axis.z);

    switch (uj.type) {
      case urdf::Joint::FIXED:
        visit(*child, body, placement);
        return;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
      case urdf::Joint::PRISMATIC: {
        if (!axis.allFinite() || axis.norm() < 1e-12) throw Error(where + "axis has zero length");
        Joint j;
        j.name = uj.name;
        j.type = uj.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
        j.parent = body;
        j.placement = placement;
        j.axis = axis.normalized();
        j.continuous = uj.type == urdf::Joint::CONTINUOUS;
        if (uj.limits) {
          if (!j.continuous) {
            const double lower = uj.limits->lower, upper = uj.limits->upper;
            if (!std::isfinite(lower) || !std::isfinite(upper) || !(lower <= upper))
              throw Error(where + "limit lower = " + num(lower) + ", upper = " + num(upper) +
                          ", expected finite values with lower <= upper");
            j.lower = lower;
            j.upper = upper;
          }
          velocity_and_effort(uj, where, j);
        } else if (!j.continuous) {
          throw Error(where + "a " +
                      std::string(j.type == JointType::kPrismatic ? "prismatic" : "revolute") +
                      " joint needs a <limit> element");
        }
        const int b = push_joint(std::move(j));
        visit(*child, b, SE3::identity());
        return;
      }
      case urdf::Joint::PLANAR: {
        // x, y translate in the plane normal to the axis, yaw turns about it (the paper's
        // omnidirectional platform).
        if (!axis.allFinite() || axis.norm() < 1e-12) throw Error(where + "axis has zero length");
        const Eigen::Vector3d n = axis.normalized();
        const Eigen::Vector3d helper =
            std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
        const Eigen::Vector3d t1 = (helper - helper.dot(n) * n).normalized();
        const Eigen::Vector3d t2 = n.cross(t1);
        const Eigen::Vector3d axes[3] = {t1, t2, n};
        const char* suffix[3] = {"_x", "_y", "_yaw"};
        int parent = body;
        for (int k = 0; k < 3; ++k) {
          Joint j;
          j.name = uj.name + suffix[k];
          j.type = k < 2 ? JointType::kPrismatic : JointType::kRevolute;
          j.parent = parent;
          j.placement = k == 0 ? placement : SE3::identity();
          j.axis = axes[k];
          j.continuous = k == 2;
          velocity_and_effort(uj, where, j);
          parent = push_joint(std::move(j));
        }
        visit(*child, parent, SE3::identity());
        return;
      }
      case urdf::Joint::FLOATING:
        throw Error(where +
                    "floating joints are not supported (Tandem models are fixed to "
                    "the world; model a mobile base as a planar joint or x/y/yaw joints)");
      default:
        throw Error(where + "unknown joint type");
    }
  }

  struct Pending {
    const urdf::Joint* joint;
    int body;
    SE3 T;  ///< body frame -> the joint's parent link frame
  };

  const urdf::ModelInterface& urdf_;
  std::string source_;
  std::vector<Joint> joints_;
  std::vector<Inertia> inertias_;
  std::vector<Frame> frames_;
  std::vector<Pending> pending_;
};

}  // namespace

std::shared_ptr<const Model> build_model_from_urdf_string(const std::string& xml,
                                                          const std::string& source) {
  const auto urdf_model = parse_collecting_errors(xml, source);
  const CutChildLinks cut(*urdf_model);
  return Builder(*urdf_model, source).build();
}

std::shared_ptr<const Model> build_model_from_urdf_file(const std::string& path) {
  return build_model_from_urdf_string(read_regular_file(path, kMaxUrdfBytes, "URDF file"), path);
}

}  // namespace tandem::dynamics
