#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_values.h>

#include <meshtie/ties/master_surface.h>

#include <boost/geometry/index/rtree.hpp>

#include <array>
#include <map>

namespace meshtie
{
  namespace bgi = boost::geometry::index;

  const FE_Q<3> &
  MasterSurface::fe(const unsigned int degree) const
  {
    auto &f = fe_cache[degree];
    if (!f)
      f = std::make_unique<FE_Q<3>>(QGaussLobatto<1>(degree + 1));
    return *f;
  }

  std::vector<RankRegion>
  all_gather_regions(const RankRegion &mine, const MPI_Comm comm)
  {
    std::array<double, 7> packed{};
    packed[0] = mine.empty ? 0. : 1.;
    for (unsigned int d = 0; d < 3; ++d)
      {
        packed[1 + d] = mine.box.get_boundary_points().first[d];
        packed[4 + d] = mine.box.get_boundary_points().second[d];
      }
    std::vector<RankRegion> all;
    for (const auto &a : Utilities::MPI::all_gather(comm, packed))
      {
        RankRegion r;
        r.empty = a[0] == 0.;
        r.box   = BoundingBox<3>(std::make_pair(Point<3>(a[1], a[2], a[3]),
                                              Point<3>(a[4], a[5], a[6])));
        all.push_back(r);
      }
    return all;
  }

  void
  MasterSurface::add_faces(
    const Body                                    &master,
    const GlobalDoFMap                            &dof_map,
    const std::vector<RankRegion>                 &regions,
    const std::function<bool(types::boundary_id)> &on_surface,
    const MPI_Comm                                 comm)
  {
    // the ranks a face goes to, face by face (a face near no rank's region
    // is not evaluated)
    std::map<unsigned int, std::vector<MasterFace>> send;
    std::vector<unsigned int>                       to;
    std::size_t                                     n_sent = 0;
    const unsigned int ns = master.scalar_fe.n_dofs_per_cell();
    FEValues<3>        fv(master.mapping(),
                   master.scalar_fe,
                   Quadrature<3>(master.scalar_fe.get_unit_support_points()),
                   update_quadrature_points);
    std::vector<types::global_dof_index> indices(master.fe.n_dofs_per_cell());
    for (const auto &cell : master.dof_handler.active_cell_iterators())
      if (cell->is_locally_owned() && cell->at_boundary())
        {
          bool evaluated = false;
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                on_surface(cell->face(f)->boundary_id()))
              {
                BoundingBox<3> box = cell->face(f)->bounding_box();
                box.extend(0.25 * cell->face(f)->diameter());
                to.clear();
                for (unsigned int r = 0; r < regions.size(); ++r)
                  if (!regions[r].empty && boxes_overlap(box, regions[r].box))
                    to.push_back(r);
                if (to.empty())
                  continue;
                ++n_sent;
                MasterFace mf;
                mf.body    = master.index;
                mf.piece   = master.piece(cell);
                mf.degree  = master.parameters.fe_degree;
                mf.face_no = f;
                if (!evaluated)
                  {
                    fv.reinit(typename Triangulation<3>::cell_iterator(cell));
                    cell->get_dof_indices(indices);
                    evaluated = true;
                  }
                mf.points = fv.get_quadrature_points();
                mf.dofs.resize(3 * ns);
                for (unsigned int c = 0; c < 3; ++c)
                  for (unsigned int k = 0; k < ns; ++k)
                    mf.dofs[c * ns + k] = dof_map.to_global(
                      master.index,
                      indices[master.fe.component_to_system_index(c, k)]);
                mf.center   = cell->face(f)->center(true);
                mf.diameter = cell->face(f)->diameter();
                mf.cell_id  = cell->id().template to_binary<3>();
                for (const unsigned int r : to)
                  send[r].push_back(mf);
              }
        }
    n_near +=
      Utilities::MPI::sum(static_cast<unsigned long long>(n_sent), comm);
    // (a map: in the order of the sending ranks, as all_gather gave them)
    for (auto &from : Utilities::MPI::some_to_some(comm, send))
      for (auto &f : from.second)
        faces.push_back(std::move(f));
  }

  void
  MasterSurface::build_index()
  {
    boxes.clear();
    oriented_boxes.clear();
    for (unsigned int i = 0; i < faces.size(); ++i)
      {
        // the face's support points (face of the cell only)
        const auto &f  = faces[i];
        const auto &q  = fe(f.degree);
        Point<3>    lo = f.center, hi = f.center;
        for (unsigned int k = 0; k < f.points.size(); ++k)
          if (q.has_support_on_face(k, f.face_no))
            for (unsigned int d = 0; d < 3; ++d)
              {
                lo[d] = std::min(lo[d], f.points[k][d]);
                hi[d] = std::max(hi[d], f.points[k][d]);
              }
        boxes.emplace_back(BoundingBox<3>(std::make_pair(lo, hi)), i);

        // oriented box: the first reference edge direction, the normal of the
        // corners' plane, and the extents of the support points along them
        std::vector<Point<3>> corner;
        for (unsigned int k = 0; k < f.points.size(); ++k)
          if (q.has_support_on_face(k, f.face_no) && corner.size() < 4)
            {
              // the first four support points on a face of FE_Q are its
              // vertices
              corner.push_back(f.points[k]);
            }
        OrientedBox  ob;
        Tensor<1, 3> t1 = corner[1] - corner[0];
        // the diagonals of the (lexicographically ordered) corners span the
        // face
        Tensor<1, 3> n =
          cross_product_3d(corner[3] - corner[0], corner[2] - corner[1]);
        if (!(n.norm() > 0) || !(t1.norm() > 0))
          {
            ob.half[0] = ob.half[1] = ob.half[2] =
              std::numeric_limits<double>::max() / 4;
            oriented_boxes.push_back(ob);
            continue;
          }
        n /= n.norm();
        t1 -= (t1 * n) * n;
        t1 /= t1.norm();
        ob.axis[0] = t1;
        ob.axis[1] = cross_product_3d(n, t1);
        ob.axis[2] = n;
        for (unsigned int k = 0; k < f.points.size(); ++k)
          if (q.has_support_on_face(k, f.face_no))
            for (unsigned int a = 0; a < 3; ++a)
              ob.half[a] =
                std::max(ob.half[a],
                         std::abs((f.points[k] - f.center) * ob.axis[a]));
        oriented_boxes.push_back(ob);
      }
    tree = pack_rtree(boxes);
  }

  bool
  MasterSurface::may_project(const unsigned int fi,
                             const Point<3>    &x,
                             const double       reach,
                             const double       inside_tolerance) const
  {
    const OrientedBox &ob = oriented_boxes[fi];
    const MasterFace  &f  = faces[fi];
    const Tensor<1, 3> d  = x - f.center;
    // the face lies in its box up to the overshoot of high-order shape
    // functions (a fraction of its bulge, 2 % of its extent along each axis);
    // a point that projects onto it lies within 'reach' along the normal
    // there, which tilts from the box's normal by about the bulge over the size
    const double bulge = ob.half[2];
    const double tilt =
      std::min(1., 4 * bulge / std::max(ob.half[0], ob.half[1]));
    for (unsigned int a = 0; a < 2; ++a)
      if (std::abs(d * ob.axis[a]) >
          ob.half[a] * (1.02 + 2 * inside_tolerance) + 0.5 * bulge +
            reach * tilt + 1e-12 * f.diameter)
        return false;
    return std::abs(d * ob.axis[2]) <= 1.5 * bulge + 0.02 * f.diameter + reach;
  }

  std::vector<unsigned int>
  MasterSurface::candidates(const Point<3>    &p,
                            const double       radius,
                            const unsigned int master) const
  {
    Point<3> lo = p, hi = p;
    for (unsigned int d = 0; d < 3; ++d)
      {
        lo[d] -= radius;
        hi[d] += radius;
      }
    std::vector<std::pair<BoundingBox<3>, unsigned int>> hits;
    tree.query(bgi::intersects(BoundingBox<3>(std::make_pair(lo, hi))),
               std::back_inserter(hits));
    std::vector<unsigned int> result;
    for (const auto &h : hits)
      if (faces[h.second].body == master)
        result.push_back(h.second);
    std::sort(result.begin(), result.end());
    return result;
  }

  const ShapeEvaluator &
  MasterSurface::evaluator(const unsigned int degree) const
  {
    auto &e = evaluator_cache[degree];
    if (!e)
      e = std::make_unique<ShapeEvaluator>(degree);
    return *e;
  }

  Projection
  MasterSurface::project(const MasterFace &f,
                         const Point<3>   &x,
                         const double      inside_tolerance,
                         const Point<3>   *start) const
  {
    const FE_Q<3>        &q  = fe(f.degree);
    const ShapeEvaluator &ev = evaluator(f.degree);
    const unsigned int    ns = q.n_dofs_per_cell();
    const unsigned int    d  = f.face_no / 2;
    const double          v  = f.face_no % 2;
    unsigned int          a[2], n_free = 0;
    for (unsigned int e = 0; e < 3; ++e)
      if (e != d)
        a[n_free++] = e;

    // start from the given point, or the closest support point of the face
    Point<3> xi;
    if (start)
      xi = *start;
    else
      {
        double      best = std::numeric_limits<double>::max();
        const auto &unit = q.get_unit_support_points();
        for (unsigned int k = 0; k < ns; ++k)
          if (q.has_support_on_face(k, f.face_no) &&
              x.distance(f.points[k]) < best)
            {
              best = x.distance(f.points[k]);
              xi   = unit[k];
            }
        xi[d] = v;
      }

    // coordinates relative to the face centre: round-off then scales with
    // the face, not with the distance of the scene from the origin
    const Point<3> &o = f.center;
    Projection      proj;
    Tensor<2, 3>    jac;
    Tensor<1, 3>    xp;
    // Newton on the face: only its (p + 1)^2 shape functions and their
    // tangential derivatives are needed (the others vanish there)
    const auto &face_nodes = ev.face_nodes(f.face_no);
    xi[d]                  = v;
    for (unsigned int it = 0; it < 40; ++it)
      {
        xp  = Tensor<1, 3>();
        jac = Tensor<2, 3>();
        Tensor<3, 3> hess;
        double       va[3][16], vb[3][16];
        ev.evaluate_1d(xi[a[0]], va);
        ev.evaluate_1d(xi[a[1]], vb);
        for (const auto &n : face_nodes)
          {
            const double a0 = va[0][n.i], a1 = va[1][n.i], a2 = va[2][n.i];
            const double b0 = vb[0][n.j], b1 = vb[1][n.j], b2 = vb[2][n.j];
            const double phi = a0 * b0, g0 = a1 * b0, g1 = a0 * b1;
            const double h00 = a2 * b0, h01 = a1 * b1, h11 = a0 * b2;
            const Tensor<1, 3> y = f.points[n.index] - o;
            for (unsigned int c = 0; c < 3; ++c)
              {
                xp[c] += phi * y[c];
                jac[c][a[0]] += y[c] * g0;
                jac[c][a[1]] += y[c] * g1;
                hess[c][a[0]][a[0]] += y[c] * h00;
                hess[c][a[0]][a[1]] += y[c] * h01;
                hess[c][a[1]][a[1]] += y[c] * h11;
              }
          }
        for (unsigned int c = 0; c < 3; ++c)
          hess[c][a[1]][a[0]] = hess[c][a[0]][a[1]];
        const Tensor<1, 3> r = (x - o) - xp;
        double             g[2], H[2][2];
        for (unsigned int i = 0; i < 2; ++i)
          {
            g[i] = 0;
            for (unsigned int c = 0; c < 3; ++c)
              g[i] += jac[c][a[i]] * r[c];
            for (unsigned int j = 0; j < 2; ++j)
              {
                double tt = 0, rh = 0;
                for (unsigned int c = 0; c < 3; ++c)
                  {
                    tt += jac[c][a[i]] * jac[c][a[j]];
                    rh += r[c] * hess[c][a[i]][a[j]];
                  }
                H[i][j] = tt - rh;
              }
          }
        double det = H[0][0] * H[1][1] - H[0][1] * H[1][0];
        if (!(det > 0 && H[0][0] > 0))
          {
            // not convex here: Gauss-Newton step
            for (unsigned int i = 0; i < 2; ++i)
              for (unsigned int j = 0; j < 2; ++j)
                {
                  H[i][j] = 0;
                  for (unsigned int c = 0; c < 3; ++c)
                    H[i][j] += jac[c][a[i]] * jac[c][a[j]];
                }
            det = H[0][0] * H[1][1] - H[0][1] * H[1][0];
          }
        if (!(std::abs(det) > 0))
          break;
        double step[2] = {(H[1][1] * g[0] - H[0][1] * g[1]) / det,
                          (-H[1][0] * g[0] + H[0][0] * g[1]) / det};
        // step control: at most half a face per iteration, stay near the face
        const double len = std::hypot(step[0], step[1]);
        if (len > 0.5)
          {
            step[0] *= 0.5 / len;
            step[1] *= 0.5 / len;
          }
        for (unsigned int i = 0; i < 2; ++i)
          xi[a[i]] = std::min(1.5, std::max(-0.5, xi[a[i]] + step[i]));
        // reference coordinates are relative to the face: 1e-11 of a face is
        // far below any tolerance and above the round-off of the step
        if (len < 1e-11)
          {
            proj.converged = true;
            break;
          }
      }
    // final evaluation at xi
    proj.values.resize(ns);
    proj.gradients.resize(ns);
    xp  = Tensor<1, 3>();
    jac = Tensor<2, 3>();
    std::vector<Tensor<1, 3>> ref_grads(ns);
    ev.evaluate(xi, proj.values, &ref_grads);
    for (unsigned int k = 0; k < ns; ++k)
      {
        const Tensor<1, 3> y = f.points[k] - o;
        xp += proj.values[k] * y;
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            jac[i][j] += y[i] * ref_grads[k][j];
      }
    const Tensor<2, 3> jit = transpose(invert(jac));
    for (unsigned int k = 0; k < ns; ++k)
      proj.gradients[k] = jit * ref_grads[k];
    Tensor<1, 3> nref;
    nref[d]     = (v == 0 ? -1. : 1.);
    proj.normal = jit * nref;
    proj.normal /= proj.normal.norm();
    proj.unit     = xi;
    proj.point    = o + xp;
    proj.distance = ((x - o) - xp).norm();
    proj.inside   = true;
    for (unsigned int i = 0; i < 2; ++i)
      proj.inside = proj.inside && xi[a[i]] >= -inside_tolerance &&
                    xi[a[i]] <= 1 + inside_tolerance;
    return proj;
  }

  Tensor<1, 3>
  MasterSurface::displacement(
    const MasterFace                                     &f,
    const Projection                                     &proj,
    const std::function<double(types::global_dof_index)> &value) const
  {
    const unsigned int ns = proj.values.size();
    Tensor<1, 3>       u;
    for (unsigned int c = 0; c < 3; ++c)
      for (unsigned int k = 0; k < ns; ++k)
        u[c] += proj.values[k] * value(f.dofs[c * ns + k]);
    return u;
  }
} // namespace meshtie
