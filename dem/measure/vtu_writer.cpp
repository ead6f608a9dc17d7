// ASCII VTK XML UnstructuredGrid writer for sphere snapshots.
//
// What this file guarantees:
//  * Floating-point values are written with 17 significant digits by std::to_chars, which is
//    independent of the process locale, so every double reads back bit for bit and a decimal
//    comma can never appear. Non-finite values are written as "nan" or "inf" as they are;
//    whether a reader accepts them is the reader's affair, the data is not altered.
//  * The layout is the plain VTK 0.1 XML schema: Points, vertex cells (type 1) with
//    connectivity i and offsets i+1, and point data radius (Float64), body (Int32),
//    species (Int32) and velocity (Float64, 3 components), which ParaView and VTK read.
//  * The snapshot appears atomically: it is written to "<path>.tmp", flushed, checked and then
//    renamed onto path. Any failure throws std::runtime_error naming the path and leaves no
//    temporary file behind when removal is possible.
#include "dem/measure/vtu_writer.h"

#include <charconv>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>

namespace demcal::dem {
namespace {

void put_double(std::ofstream& os, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  os.write(buf, res.ptr - buf);
}

template <typename Int>
void put_int(std::ofstream& os, Int v) {
  char buf[24];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  os.write(buf, res.ptr - buf);
}

void open_array(std::ofstream& os, const char* type, const char* name, int components) {
  os << "        <DataArray type=\"" << type << '"';
  if (name != nullptr) os << " Name=\"" << name << '"';
  if (components > 1) os << " NumberOfComponents=\"" << components << '"';
  os << " format=\"ascii\">\n";
}

void close_array(std::ofstream& os) { os << "        </DataArray>\n"; }

void put_vectors(std::ofstream& os, const std::vector<Vec3>& v) {
  for (const Vec3& p : v) {
    os << "          ";
    put_double(os, p.x());
    os << ' ';
    put_double(os, p.y());
    os << ' ';
    put_double(os, p.z());
    os << '\n';
  }
}

template <typename T>
void put_scalars(std::ofstream& os, const std::vector<T>& v) {
  for (const T& x : v) {
    os << "          ";
    if constexpr (std::is_floating_point_v<T>) {
      put_double(os, x);
    } else {
      put_int(os, x);
    }
    os << '\n';
  }
}

void write_body(std::ofstream& os, const VtuPoints& p) {
  const std::size_t n = p.position.size();
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
     << "  <UnstructuredGrid>\n"
     << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n";
  os << "      <PointData Scalars=\"radius\"" << (p.velocity.empty() ? "" : " Vectors=\"velocity\"")
     << ">\n";
  open_array(os, "Float64", "radius", 1);
  put_scalars(os, p.radius);
  close_array(os);
  if (!p.body.empty()) {
    open_array(os, "Int32", "body", 1);
    put_scalars(os, p.body);
    close_array(os);
  }
  if (!p.species.empty()) {
    open_array(os, "Int32", "species", 1);
    put_scalars(os, p.species);
    close_array(os);
  }
  if (!p.velocity.empty()) {
    open_array(os, "Float64", "velocity", 3);
    put_vectors(os, p.velocity);
    close_array(os);
  }
  os << "      </PointData>\n"
     << "      <Points>\n";
  open_array(os, "Float64", "Points", 3);
  put_vectors(os, p.position);
  close_array(os);
  os << "      </Points>\n"
     << "      <Cells>\n";
  open_array(os, "Int64", "connectivity", 1);
  for (std::size_t i = 0; i < n; ++i) {
    os << "          ";
    put_int(os, static_cast<long long>(i));
    os << '\n';
  }
  close_array(os);
  open_array(os, "Int64", "offsets", 1);
  for (std::size_t i = 0; i < n; ++i) {
    os << "          ";
    put_int(os, static_cast<long long>(i + 1));
    os << '\n';
  }
  close_array(os);
  open_array(os, "UInt8", "types", 1);
  for (std::size_t i = 0; i < n; ++i) os << "          1\n";
  close_array(os);
  os << "      </Cells>\n"
     << "    </Piece>\n"
     << "  </UnstructuredGrid>\n"
     << "</VTKFile>\n";
}

}  // namespace

void write_vtu(const std::string& path, const VtuPoints& points) {
  const std::size_t n = points.position.size();
  auto check = [&](std::size_t size, const char* name, bool optional) {
    if (size == n || (optional && size == 0)) return;
    throw std::invalid_argument(std::string("write_vtu: ") + name + " has " +
                                std::to_string(size) + " entries for " + std::to_string(n) +
                                " points ('" + path + "')");
  };
  check(points.radius.size(), "radius", false);
  check(points.body.size(), "body", true);
  check(points.species.size(), "species", true);
  check(points.velocity.size(), "velocity", true);

  const std::string tmp = path + ".tmp";
  std::error_code ignored;
  {
    std::ofstream os(tmp, std::ios::out | std::ios::trunc | std::ios::binary);
    if (!os) throw std::runtime_error("write_vtu: cannot open '" + path + "' for writing");
    write_body(os, points);
    os.flush();
    if (!os) {
      os.close();
      std::filesystem::remove(tmp, ignored);
      throw std::runtime_error("write_vtu: failed while writing '" + path + "'");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("write_vtu: cannot move the snapshot onto '" + path +
                             "': " + ec.message());
  }
}

}  // namespace demcal::dem
