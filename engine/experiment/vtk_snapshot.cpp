#include "engine/experiment/vtk_snapshot.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/experiment/number_format.h"

namespace edwards {
namespace {

// The ASCII reader wants a token per value: a non-finite number (which the world never holds:
// it stops the run first) is written as 0 rather than as the empty CSV field.
void append_value(std::string& out, double value) {
  if (std::isfinite(value)) {
    append_number(out, value);
  } else {
    out += '0';
  }
}

struct CellArrays {
  std::vector<long long> id;
  std::vector<int> is_wall;
  std::vector<int> is_contact;
  std::vector<double> circumradius;
  std::vector<int> sides;
  std::vector<Vec2> velocity;
  std::vector<double> angular_velocity;
  std::vector<double> normal_force;
  std::vector<double> tangential_force;
  std::vector<Vec2> force;

  void add(long long cell_id, int wall, int contact, double r, int n, Vec2 v, double omega,
           double fn, double ft, Vec2 f) {
    id.push_back(cell_id);
    is_wall.push_back(wall);
    is_contact.push_back(contact);
    circumradius.push_back(r);
    sides.push_back(n);
    velocity.push_back(v);
    angular_velocity.push_back(omega);
    normal_force.push_back(fn);
    tangential_force.push_back(ft);
    force.push_back(f);
  }
};

// Cells of one kind (Lines or Polys): their points are appended to the shared point list.
struct Cells {
  std::vector<long long> connectivity;
  std::vector<long long> offsets;  // end of each cell in `connectivity`, as VTK wants

  void add(std::vector<Vec2>& points, std::initializer_list<Vec2> vertices) {
    for (Vec2 p : vertices) add_point(points, p);
    close();
  }
  void add_point(std::vector<Vec2>& points, Vec2 p) {
    connectivity.push_back(static_cast<long long>(points.size()));
    points.push_back(p);
  }
  void close() { offsets.push_back(static_cast<long long>(connectivity.size())); }
};

void open_array(std::string& out, const char* type, const char* name, int components) {
  out += "        <DataArray type=\"";
  out += type;
  out += "\" Name=\"";
  out += name;
  out += "\"";
  if (components > 1) out += " NumberOfComponents=\"" + std::to_string(components) + "\"";
  out += " format=\"ascii\">\n         ";
}

void close_array(std::string& out) { out += "\n        </DataArray>\n"; }

template <typename T>
void write_ints(std::string& out, const char* type, const char* name, const std::vector<T>& v) {
  open_array(out, type, name, 1);
  for (T x : v) {
    out += ' ';
    out += std::to_string(x);
  }
  close_array(out);
}

void write_doubles(std::string& out, const char* name, const std::vector<double>& v) {
  open_array(out, "Float64", name, 1);
  for (double x : v) {
    out += ' ';
    append_value(out, x);
  }
  close_array(out);
}

void write_vectors(std::string& out, const char* name, const std::vector<Vec2>& v) {
  open_array(out, "Float64", name, 3);
  for (Vec2 x : v) {
    out += ' ';
    append_value(out, x.x);
    out += ' ';
    append_value(out, x.y);
    out += " 0";
  }
  close_array(out);
}

void write_cells(std::string& out, const char* tag, const Cells& cells) {
  out += "      <";
  out += tag;
  out += ">\n";
  write_ints(out, "Int64", "connectivity", cells.connectivity);
  write_ints(out, "Int64", "offsets", cells.offsets);
  out += "      </";
  out += tag;
  out += ">\n";
}

}  // namespace

void write_vtk_snapshot(const World& world, const std::string& path) {
  const int n = world.body_count();
  std::vector<Vec2> points;
  Cells lines;
  Cells polys;
  CellArrays lines_data;
  CellArrays polys_data;

  for (std::size_t k = 0; k < world.contacts().size(); ++k) {
    const ContactRecord& c = world.contacts()[k];
    const ContactOutput& o = world.contact_outputs()[k];
    if (!c.touching) continue;
    const auto i = static_cast<int>(c.pair.i);
    const auto j = static_cast<int>(c.pair.j);
    const Vec2 f = -o.force.normal * o.normal - o.force.tangential * perp(o.normal);
    if (j < n) {
      lines.add(points, {world.position(i), o.point, world.position(j)});
    } else {
      lines.add(points, {world.position(i), o.point});
    }
    lines_data.add(-1, 0, 1, 0.0, 0, {}, 0.0, o.force.normal, o.force.tangential, f);
  }

  std::vector<Vec2> vertices;
  for (int i = 0; i < n; ++i) {
    world.body_vertices(i, vertices);
    for (Vec2 p : vertices) polys.add_point(points, p);
    polys.close();
    const GrainShape& s = world.shape(i);
    polys_data.add(i, 0, 0, s.circumradius, s.sides, world.velocity(i), world.angular_velocity(i),
                   0.0, 0.0, {});
  }
  const auto& walls = world.walls();
  for (std::size_t w = 0; w < walls.size(); ++w) {
    for (Vec2 p : walls[w].vertices) polys.add_point(points, p);
    polys.close();
    polys_data.add(static_cast<long long>(w), 1, 0, 0.0, 4, {}, 0.0, 0.0, 0.0, {});
  }

  // Cell ids (and so cell data) run over the Verts, then the Lines, then the Polys and Strips;
  // with no Verts or Strips here, the contacts come first.
  CellArrays cells = std::move(lines_data);
  auto append = [](auto& to, const auto& from) { to.insert(to.end(), from.begin(), from.end()); };
  append(cells.id, polys_data.id);
  append(cells.is_wall, polys_data.is_wall);
  append(cells.is_contact, polys_data.is_contact);
  append(cells.circumradius, polys_data.circumradius);
  append(cells.sides, polys_data.sides);
  append(cells.velocity, polys_data.velocity);
  append(cells.angular_velocity, polys_data.angular_velocity);
  append(cells.normal_force, polys_data.normal_force);
  append(cells.tangential_force, polys_data.tangential_force);
  append(cells.force, polys_data.force);

  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <PolyData>\n";
  out += "    <FieldData>\n";
  out +=
      "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
      "format=\"ascii\">";
  append_value(out, world.time());
  out += "</DataArray>\n";
  out += "    </FieldData>\n";
  out += "    <Piece NumberOfPoints=\"" + std::to_string(points.size()) +
         "\" NumberOfVerts=\"0\" NumberOfLines=\"" + std::to_string(lines.offsets.size()) +
         "\" NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(polys.offsets.size()) +
         "\">\n";
  out += "      <Points>\n";
  write_vectors(out, "Points", points);
  out += "      </Points>\n";
  write_cells(out, "Lines", lines);
  write_cells(out, "Polys", polys);
  out += "      <CellData Scalars=\"id\" Vectors=\"velocity\">\n";
  write_ints(out, "Int64", "id", cells.id);
  write_ints(out, "UInt8", "is_wall", cells.is_wall);
  write_ints(out, "UInt8", "is_contact", cells.is_contact);
  write_doubles(out, "circumradius", cells.circumradius);
  write_ints(out, "Int32", "sides", cells.sides);
  write_vectors(out, "velocity", cells.velocity);
  write_doubles(out, "angular_velocity", cells.angular_velocity);
  write_doubles(out, "normal_force", cells.normal_force);
  write_doubles(out, "tangential_force", cells.tangential_force);
  write_vectors(out, "force", cells.force);
  out += "      </CellData>\n";
  out += "    </Piece>\n";
  out += "  </PolyData>\n";
  out += "</VTKFile>\n";

  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr) {
    throw std::runtime_error("cannot write snapshot " + path + ": " + std::strerror(errno));
  }
  const bool written = std::fwrite(out.data(), 1, out.size(), file) == out.size();
  const int saved_errno = errno;
  if (std::fclose(file) != 0 || !written) {
    throw std::runtime_error("cannot write snapshot " + path + ": " +
                             std::strerror(written ? errno : saved_errno));
  }
}

}  // namespace edwards
