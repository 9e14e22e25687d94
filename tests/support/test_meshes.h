// Meshes the tests build themselves, so that no test needs files from outside the repo.
#pragma once

#include <cstdint>
#include <string>

#include "patchwave/mesh.h"

namespace patchwave::test {

TriMesh icosahedron();  // 12 V, 20 F, closed, genus 0, unit circumradius
// Two icosahedra, the second moved so that its vertex 0 lies `gap` (along x) from the
// first's vertex 3 (0: at the very place, a copy of it). 24 V, 40 F.
TriMesh touchingIcosahedra(double gap);
TriMesh cube(double size = 1.0);            // 8 V, 12 F, [0,size]^3, outward faces
TriMesh uvSphere(int rings, int segments);  // closed, genus 0, unit radius
// The unit cube [0,1]^3 with each side an n x n grid, irregular: vertices moved within
// their side (or along their edge) by up to a third of a cell, diagonals at random. Its
// 12 edges are 90-degree creases between 8 corners.
TriMesh irregularBox(int n, uint32_t seed);
// A CAD-like part (fandisk-like): a block 2 x 1 x 0.8 whose edge at x = 2, y = 1 is
// rounded by a quarter cylinder of radius 0.4, tangent to both sides. Its other edges are
// 90-degree creases; the caps' creases curve along the fillet, which itself is smooth.
TriMesh filletedBlock(double spacing = 0.1);
// Torus (genus 1) with `nu` x `nv` quads split in two; every vertex has valence 6.
TriMesh torus(int nu, int nv, double major = 1.0, double minor = 0.35);
// Open cylinder (two boundary loops), `nu` around, `nv` along.
TriMesh cylinder(int nu, int nv);
// Unit square [0,1]^2 at z = 0 split into n x n x 2 triangles (one boundary loop).
TriMesh grid(int n);
// Linear 1-to-4 subdivision of a mesh, `levels` times, faces in hierarchical order.
TriMesh midpointSubdivide(const TriMesh& mesh, int levels);
// Random permutation of vertex and face order and of the rotation inside each face.
TriMesh shuffled(const TriMesh& mesh, uint32_t seed);
// Writes bytes to a fresh file under the system temp dir; returns its path.
std::string writeTempFile(const std::string& name, const std::string& bytes);

}  // namespace patchwave::test
