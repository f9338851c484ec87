// Loads a URDF with SDFormat's own parser (the one Gazebo uses) and prints what it
// made of it as JSON: errors, links with masses, joints with type, parent, child and
// limits. Built by the client tests against Debian's libsdformat-dev.
#include <sdf/sdf.hh>

#include <iostream>
#include <sstream>
#include <string>

static std::string esc(const std::string &s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') { o += "\\n"; continue; }
    o += c;
  }
  return o;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    std::cerr << "usage: sdf_dump FILE.urdf\n";
    return 2;
  }
  sdf::Root root;
  sdf::Errors errors = root.Load(argv[1]);
  std::ostringstream out;
  out.precision(17);
  out << "{\"errors\": [";
  for (size_t i = 0; i < errors.size(); ++i)
    out << (i ? ", " : "") << "\"" << esc(errors[i].Message()) << "\"";
  out << "], \"models\": [";
  if (const sdf::Model *model = root.Model()) {
    out << "{\"name\": \"" << esc(model->Name()) << "\", \"self_collide\": "
        << (model->SelfCollide() ? "true" : "false") << ", \"links\": [";
    for (uint64_t i = 0; i < model->LinkCount(); ++i) {
      const sdf::Link *l = model->LinkByIndex(i);
      out << (i ? ", " : "") << "{\"name\": \"" << esc(l->Name()) << "\", \"mass\": " << l->Inertial().MassMatrix().Mass()
          << ", \"collisions\": " << l->CollisionCount() << ", \"visuals\": " << l->VisualCount() << "}";
    }
    out << "], \"joints\": [";
    for (uint64_t i = 0; i < model->JointCount(); ++i) {
      const sdf::Joint *j = model->JointByIndex(i);
      const sdf::JointAxis *a = j->Axis(0);
      out << (i ? ", " : "") << "{\"name\": \"" << esc(j->Name()) << "\", \"type\": " << static_cast<int>(j->Type())
          << ", \"parent\": \"" << esc(j->ParentLinkName()) << "\", \"child\": \"" << esc(j->ChildLinkName()) << "\"";
      if (a) out << ", \"lower\": " << a->Lower() << ", \"upper\": " << a->Upper();
      out << "}";
    }
    out << "]}";
  }
  out << "]}\n";
  std::cout << out.str();
  return errors.empty() ? 0 : 1;
}
