#pragma once
// Reading and writing surface and volume meshes. Vertex order and count of a surface are
// preserved exactly (ground-truth correspondences are vertex indices).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace unfold::io {

/// A triangle surface: V is n x 3 (coordinates, file units), F is m x 3 (0-based vertex indices).
struct SurfaceMesh {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
};

/// A tetrahedral mesh: V is n x 3, T is k x 4 (0-based, positively oriented), F is the optional
/// boundary triangle list b x 3 (may be empty).
struct TetMesh {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  Eigen::MatrixXi F;
};

/// Reads a surface mesh: OFF (COFF/NOFF, comments, polygons), OBJ (v/vt/vn, negative indices,
/// polygons), PLY (ASCII, binary little/big endian), STL (ASCII, binary; duplicate vertices merged).
/// Polygons are triangulated inside themselves (io/polygon_triangulation.cpp): a convex one by the
/// fan from its first corner (from another corner when that would give a zero-area triangle), a
/// quad with one reflex corner by the fan from that corner, any other concave one (or a convex one
/// whose every corner has a flat neighbour) by a constrained Delaunay triangulation in its plane,
/// and by the file's own fan when that triangulation fails. A trailing .gz or .xz is decompressed transparently.
/// Throws unfold::Error("PATH: what is wrong") on any malformed input.
/// (STL: exactly equal coordinates become one vertex, numbered in first-seen order; every other
/// format keeps the file's vertices, unreferenced ones included, in file order.)
SurfaceMesh read_surface(const std::filesystem::path& path);

/// Writes a surface mesh; format from the extension (.off, .obj, .ply, .stl; optional .gz/.xz).
/// Atomic: written to a temp file in the same folder and renamed.
/// Text formats (.off, .obj) write the shortest decimal that reads back as the same double; .ply is
/// binary little endian with double coordinates (exact); .stl is binary, hence float coordinates,
/// and loses unreferenced vertices. Throws on out-of-range indices or non-finite coordinates.
void write_surface(const std::filesystem::path& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// What write_surface(path, V, F) writes, as (file, bytes before compression) for
/// write_files_atomic, so that a command writes its outputs in one all-or-nothing step. Checks and
/// throws as write_surface, before anything is written.
std::vector<std::pair<std::filesystem::path, std::string>> surface_files(const std::filesystem::path& path,
                                                                         const Eigen::MatrixXd& V,
                                                                         const Eigen::MatrixXi& F);

/// Reads a volume mesh: TetGen .node/.ele (pass either file or the base name) or Medit .mesh.
/// Tetrahedra with negative signed volume get two corners swapped, so T is positively oriented.
/// F holds Medit's Triangles section; it is empty for TetGen input.
TetMesh read_tet_mesh(const std::filesystem::path& path);

/// Writes a volume mesh: .mesh (Medit) or .node/.ele (TetGen, both files written). Atomic.
void write_tet_mesh(const std::filesystem::path& path, const TetMesh& mesh);

/// What write_tet_mesh(path, mesh) writes (one .mesh, or the .node and .ele pair), as
/// surface_files does for a surface.
std::vector<std::pair<std::filesystem::path, std::string>> tet_mesh_files(const std::filesystem::path& path,
                                                                          const TetMesh& mesh);

/// The .ele file that write_tet_mesh writes beside the .node output `node_path`, compression
/// suffix kept: t.node -> t.ele, t.node.gz -> t.ele.gz.
std::filesystem::path tetgen_ele_path(const std::filesystem::path& node_path);

/// The whole file as bytes, decompressed when the name ends in .gz or .xz.
std::string read_file_bytes(const std::filesystem::path& path);

/// Writes bytes atomically (temp file in the same folder, then rename); compresses on .gz/.xz.
/// A symlink is written through to its target (the link stays); an existing special file (a
/// device such as /dev/null or /dev/stdout, a FIFO) is written straight into, not replaced.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// The same for several files (path, bytes) at once: all get their new content or, on an error,
/// every regular file keeps (or gets back) its old content and a new one is removed again (every
/// content goes to a temp file first; a file to be replaced keeps a hard link to its old content
/// until all are renamed, where the file system allows one). Bytes already written into a special file cannot be taken back, so
/// special files are written last. Throws Error(path, ...) naming the file that failed.
void write_files_atomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files);

/// Throws the Error write_file_atomic would give for `path` when it cannot be written at all:
/// no file name, a folder of that name, a missing or unwritable folder. For checking every output
/// of a command before its work, so a bad path fails at once and no other output is written.
/// A file is created and removed in the target's folder to find out (root may write everywhere
/// access() looks, but not into /proc or a read-only mount).
void check_output_path(const std::filesystem::path& path);

/// Throws Error(PATH, ...) when two of the outputs name one file (after resolving symlinks and
/// relative parts), so that one output of a command does not overwrite another, or when an
/// output is one of the inputs (also through a hard link), which the command would replace: a
/// report written over the database it came from, a map over a mesh. Special files (/dev/stdout,
/// a FIFO) are written through, never replaced, and are not compared with the inputs.
void check_distinct_outputs(const std::vector<std::filesystem::path>& outputs,
                            const std::vector<std::filesystem::path>& inputs = {});

/// Creates folder `dir` and its parents if needed; Error(dir, ...) when a file of that name is in
/// the way or the folder cannot be created.
void create_output_folder(const std::filesystem::path& dir);

/// Throws Error(dir, ...) unless create_output_folder(dir) would succeed, and Error(dir / file,
/// ...) unless each of `files` could then be written in it (check_output_path on each when dir
/// exists). Creates nothing: a
/// command checks its output folder with this before long work and creates it after.
void check_output_folder(const std::filesystem::path& dir, const std::vector<std::string>& files);

/// File extension without compression suffix, lower case: "a/b.OFF.xz" -> ".off".
std::string mesh_extension(const std::filesystem::path& path);

}  // namespace unfold::io
