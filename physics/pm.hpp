// The long-range part of TreePM gravity in a periodic box (docs/physics.md#treepm): the
// particles' mass on a mesh (physics/mesh), the potential of the density contrast from
// FFTW with the Green's function -4 pi G / k^2 exp(-k^2 r_s^2), the assignment window
// divided out twice (assignment and interpolation), accelerations by spectral gradients,
// interpolated back with the same weights. The tree supplies the rest, each pair's force
// times the complement erfc(r / 2 r_s) + (r / r_s sqrt(pi)) exp(-r^2 / 4 r_s^2).
#pragma once
#include <array>
#include <complex>
#include <memory>
#include <vector>

#include "mesh.hpp"
#include "particles.hpp"
#include "processes.hpp"

namespace protogal {

class ParticleMesh {
 public:
  /// n^3 cells on a periodic box of side `box`; split scale r_s (internal length).
  ParticleMesh(int n, double box, double G, double split, MeshAssignment scheme = MeshAssignment::tsc);
  /// Adds the long-range acceleration and potential of all particles (of every process) to
  /// those of `which`. On several processes each holds a slab of the mesh's planes (FFTW's
  /// MPI transforms): the particles go to the processes whose planes their stencils touch,
  /// and those planes' parts of the interpolation come back, added in rank order.
  void add_long_range(const ParticleStore& p, const std::vector<uint32_t>& which, std::vector<Vec3>& acc,
                      std::vector<double>& pot, const ProcessGroup& processes) const;
  double split() const { return split_; }

 private:
  /// The meshes and FFTW plans, made once and reused by every call (fresh meshes cost more
  /// in page faults and zeroing than the transforms).
  struct Workspace;
  struct WorkspaceDeleter {
    void operator()(Workspace* w) const;
  };
  /// Made at the first call (every process together, on several), so that a mesh that is
  /// never used costs nothing.
  Workspace& workspace(const ProcessGroup& processes) const;
  int n_;
  double box_, G_, split_;
  MeshAssignment scheme_;
  mutable std::unique_ptr<Workspace, WorkspaceDeleter> ws_;
};

}  // namespace protogal
