// Exact nearest neighbour under the planner's weighted metric, in an incremental k-d tree.
//
// A state is (q (nq), poses (M, 3)); the metric (planner/planning/metric.py) is
//     Dist = w_q |q - q'| + sum_i w_i sqrt(dx_i^2 + dy_i^2 + (s * wrap(dtheta_i))^2),
// a sum of norms, each over its own group of coordinates. The tree splits single coordinates (a
// heading in its value wrapped to [-pi, pi)) and keeps each cell's bounding box. A cell's lower
// bound is the metric evaluated on the query's per-coordinate gaps to its box (a heading's gap is
// its circular distance to the box's arc): no state in the cell is nearer. Search is depth first,
// the child with the smaller bound first, pruning a cell whose bound exceeds the best distance
// found; equal distances go to the lowest index. So the answer is that of a scan over every state
// with distance() below, which sums in a fixed order (numpy's reductions and BLAS's dot in Metric
// may differ from it, and from one machine to another, in the last bits).
//
// Leaves hold up to kBucket states, their coordinates in one block; a full leaf splits at the
// median of its widest coordinate (spread weighted as the metric weighs it), so the tree adapts to
// where the search puts nodes. Splits chosen from a leaf's few states are poor high in the tree, so
// the whole tree is rebuilt each time it has grown kRegrow times (all rebuilds over a 47,500-node
// growth took about 0.5 s): every cell split at the midpoint
// of the coordinate whose states vary most (weighted variance), which measured fewer states and
// boxes visited per query than the median of the widest coordinate (benchmarks/nearest.py).
// Boxes are stored in single precision rounded outwards (they only bound), the two children of a
// cell side by side: a query is bound by memory, not arithmetic.
// Building is deterministic: it depends only on the states and their order.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace nn {

constexpr int kBucket = 6;
constexpr double kRegrow = 1.2;  // the tree is rebuilt whenever it has grown this many times since the last
constexpr int64_t kFirstRebuild = 256;
constexpr double kTwoPi = 6.283185307179586;
constexpr double kPi = 3.141592653589793;

// A heading difference wrapped to [-pi, pi): itself when it is in range, else (theta + pi) mod 2 pi - pi
// (np.mod's sign rule), as planner.util.wrap_angle does for a float.
inline double wrap(double theta) {
    if (theta >= -kPi && theta < kPi) return theta;
    double m = std::fmod(theta + kPi, kTwoPi);
    if (m < 0.0) m += kTwoPi;
    else if (m == 0.0) m = 0.0;
    return m - kPi;
}

// |a| on the circle for a in (-2 pi, 2 pi): the distance between two headings in [-pi, pi).
inline double circular(double a) {
    a = std::fabs(a);
    return a > kPi ? kTwoPi - a : a;
}

inline float down(double v) {  // the largest float <= v
    float f = (float)v;
    return (double)f > v ? std::nextafter(f, -INFINITY) : f;
}

inline float up(double v) {  // the smallest float >= v
    float f = (float)v;
    return (double)f < v ? std::nextafter(f, INFINITY) : f;
}

struct Cell {
    int32_t dim;    // split coordinate; -1 for a leaf
    int32_t child;  // a split's left child (its right is child + 1); a leaf's index into Tree::leaves
    double split;   // coordinate <= split goes left
};

struct Leaf {
    std::vector<int32_t> items;  // its states
    std::vector<double> data;    // their coordinates as given, (items, dim)
};

struct Tree {
    int nq, m, dim;
    double wq, scale;
    std::vector<double> w;       // (M,)
    std::vector<double> raw;     // (n, dim): q then poses as given
    std::vector<double> key;     // (n, dim): the same with headings wrapped (the tree's coordinates)
    std::vector<double> cw;      // (dim,) each coordinate's weight for spread
    std::vector<int> heaviest;   // the objects by weight, heaviest first
    std::vector<Cell> cells;
    std::vector<float> boxes;    // (cells, 2, dim): each cell's lower, then upper ends, rounded outwards
    std::vector<Leaf> leaves;
    int64_t n = 0;
    int64_t next_rebuild = kFirstRebuild;
    int64_t visited = 0;         // states evaluated by the last query
    int64_t bounded = 0;         // cells bounded by the last query

    Tree(int nq_, int m_, double wq_, const double* w_, double scale_)
        : nq(nq_), m(m_), dim(nq_ + 3 * m_), wq(wq_), scale(scale_), w(w_, w_ + m_) {
        cw.assign(dim, wq);
        for (int i = 0; i < m; ++i) {
            cw[nq + 3 * i] = cw[nq + 3 * i + 1] = w[i];
            cw[nq + 3 * i + 2] = w[i] * scale;
        }
        for (int i = 0; i < m; ++i) heaviest.push_back(i);
        std::stable_sort(heaviest.begin(), heaviest.end(), [&](int a, int b) { return w[a] > w[b]; });
        new_leaf();
    }

    // The metric from the state with coordinates x to (q, p): the arm's part, then each object's in
    // turn, summed in that order. Stops with a partial sum once it exceeds limit (the terms are not
    // negative and rounding is monotone, so the whole sum would exceed it too).
    double distance_to(const double* x, const double* q, const double* p, double limit = INFINITY) const {
        double s = 0.0;
        for (int j = 0; j < nq; ++j) {
            double d = x[j] - q[j];
            s += d * d;
        }
        double d = std::sqrt(s) * wq;
        if (m == 0 || d > limit) return d;
        double o = 0.0;
        for (int k = 0; k < m; ++k) {
            const double* a = x + nq + 3 * k;
            const double* b = p + 3 * k;
            double dx = a[0] - b[0], dy = a[1] - b[1];
            double dt = wrap(a[2] - b[2]) * scale;
            double e = std::sqrt(dx * dx + dy * dy + dt * dt);
            o += e * w[k];
            if (d + o > limit) break;
        }
        return d + o;
    }

    double distance(int64_t i, const double* q, const double* p) const { return distance_to(&raw[i * dim], q, p); }

    float* box(int32_t c) { return &boxes[(size_t)c * 2 * dim]; }
    const float* box(int32_t c) const { return &boxes[(size_t)c * 2 * dim]; }

    int32_t new_cells(int count) {  // empty cells (leaves to be), boxes empty
        int32_t first = (int32_t)cells.size();
        for (int i = 0; i < count; ++i) cells.push_back({-1, -1, 0.0});
        boxes.resize(cells.size() * 2 * dim);
        for (int32_t c = first; c < (int32_t)cells.size(); ++c) {
            float* b = box(c);
            std::fill(b, b + dim, INFINITY);
            std::fill(b + dim, b + 2 * dim, -INFINITY);
        }
        return first;
    }

    void new_leaf() {
        int32_t c = new_cells(1);
        cells[c].child = (int32_t)leaves.size();
        leaves.emplace_back();
    }

    void grow(int32_t c, const double* k) {
        float* b = box(c);
        for (int j = 0; j < dim; ++j) {
            if (k[j] < (double)b[j]) b[j] = down(k[j]);
            if (k[j] > (double)b[dim + j]) b[dim + j] = up(k[j]);
        }
    }

    void put(int32_t c, int32_t i) {
        Leaf& leaf = leaves[cells[c].child];
        leaf.items.push_back(i);
        leaf.data.insert(leaf.data.end(), &raw[(int64_t)i * dim], &raw[(int64_t)i * dim] + dim);
        grow(c, &key[(int64_t)i * dim]);
    }

    void split_leaf(int32_t c) {
        const std::vector<int32_t>& items = leaves[cells[c].child].items;
        int best = -1;
        double spread = 0.0;
        for (int j = 0; j < dim; ++j) {
            double lo = INFINITY, hi = -INFINITY;
            for (int32_t i : items) {
                double v = key[(int64_t)i * dim + j];
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
            double s = (hi - lo) * cw[j];
            if (s > spread) { spread = s; best = j; }
        }
        if (best < 0) return;  // every state in the leaf is the same: let it grow
        std::vector<double> v;
        v.reserve(items.size());
        for (int32_t i : items) v.push_back(key[(int64_t)i * dim + best]);
        std::sort(v.begin(), v.end());
        size_t h = v.size() / 2;
        double split = 0.5 * (v[h - 1] + v[h]);
        if (!(split < v.back())) split = v[h - 1];  // the mean rounded up to the top: split below it
        if (!(split < v.back())) return;
        int32_t leaf = cells[c].child;
        std::vector<int32_t> moved;
        moved.swap(leaves[leaf].items);
        std::vector<double>().swap(leaves[leaf].data);
        int32_t l = new_cells(2);
        cells[l].child = leaf;  // the left child keeps the leaf's storage
        cells[l + 1].child = (int32_t)leaves.size();
        leaves.emplace_back();
        for (int32_t i : moved) put(key[(int64_t)i * dim + best] <= split ? l : l + 1, i);
        cells[c] = {best, l, split};
    }

    // Rebuild the tree over every state so far: each cell split at the midpoint of the coordinate
    // with the largest weighted variance. Incremental splits are chosen from a leaf's few states; a
    // rebuild chooses them from all.
    void rebuild() {
        cells.clear();
        boxes.clear();
        leaves.clear();
        std::vector<int32_t> order(n);
        for (int64_t i = 0; i < n; ++i) order[i] = (int32_t)i;
        int32_t root = new_cells(1);
        build(root, order.data(), (int64_t)order.size());
    }

    void build(int32_t c, int32_t* items, int64_t count) {
        std::vector<double> lo(dim, INFINITY), hi(dim, -INFINITY);
        for (int64_t a = 0; a < count; ++a) {
            const double* k = &key[(int64_t)items[a] * dim];
            for (int j = 0; j < dim; ++j) {
                lo[j] = std::min(lo[j], k[j]);
                hi[j] = std::max(hi[j], k[j]);
            }
        }
        float* b = box(c);
        int best = -1;
        double spread = 0.0;
        for (int j = 0; j < dim; ++j) {
            b[j] = down(lo[j]);
            b[dim + j] = up(hi[j]);
            if (!(hi[j] > lo[j])) continue;
            double mean = 0.0, var = 0.0;
            for (int64_t a = 0; a < count; ++a) mean += key[(int64_t)items[a] * dim + j];
            mean /= (double)count;
            for (int64_t a = 0; a < count; ++a) {
                double e = key[(int64_t)items[a] * dim + j] - mean;
                var += e * e;
            }
            double s = var * cw[j] * cw[j];
            if (s > spread) { spread = s; best = j; }
        }
        if (count <= kBucket || best < 0) {
            cells[c].child = (int32_t)leaves.size();
            leaves.emplace_back();
            Leaf& leaf = leaves.back();
            std::sort(items, items + count);
            for (int64_t a = 0; a < count; ++a) {
                leaf.items.push_back(items[a]);
                leaf.data.insert(leaf.data.end(), &raw[(int64_t)items[a] * dim], &raw[(int64_t)items[a] * dim] + dim);
            }
            return;
        }
        double split = 0.5 * (lo[best] + hi[best]);
        // everything <= split goes left
        int64_t mid = std::partition(items, items + count, [&](int32_t x) { return key[(int64_t)x * dim + best] <= split; }) - items;
        if (mid == count) {  // the midpoint rounded to the top value: split below it
            mid = std::partition(items, items + count, [&](int32_t x) { return key[(int64_t)x * dim + best] < split; }) - items;
            double lower = -INFINITY;
            for (int64_t a = 0; a < mid; ++a) lower = std::max(lower, key[(int64_t)items[a] * dim + best]);
            split = lower;
        }
        int32_t l = new_cells(2);
        cells[c].dim = best;
        cells[c].child = l;
        cells[c].split = split;
        build(l, items, mid);
        build(l + 1, items + mid, count - mid);
    }

    int64_t add(const double* q, const double* p) {
        int64_t i = n++;
        raw.insert(raw.end(), q, q + nq);
        raw.insert(raw.end(), p, p + 3 * m);
        key.insert(key.end(), raw.end() - dim, raw.end());
        double* k = &key[i * dim];
        for (int a = 0; a < m; ++a) k[nq + 3 * a + 2] = wrap(k[nq + 3 * a + 2]);
        int32_t c = 0;
        while (cells[c].dim >= 0) {
            grow(c, k);
            c = cells[c].child + (k[cells[c].dim] <= cells[c].split ? 0 : 1);
        }
        put(c, (int32_t)i);
        if ((int)leaves[cells[c].child].items.size() > kBucket) split_leaf(c);
        if (n >= next_rebuild) {
            rebuild();
            next_rebuild = std::max<int64_t>(n + 1, (int64_t)(kRegrow * (double)n));
        }
        return i;
    }

    // A coordinate's gap from the query's v to [lo, hi]; a heading's: its circular distance to the arc.
    static double gap(double v, double lo, double hi) { return std::max(lo - v, 0.0) + std::max(v - hi, 0.0); }
    static double heading_gap(double v, double lo, double hi) {
        if (v >= lo && v <= hi) return 0.0;
        return std::min(circular(v - lo), circular(v - hi));
    }

    // The metric on the query's gaps to cell c's box: no state in the cell is nearer. The sum stops
    // once it exceeds limit (the heaviest objects first, so it stops soon): a partial sum bounds too.
    double bound(int32_t c, const double* k, double limit) const {
        const float* lo = box(c);
        const float* hi = lo + dim;
        double a = 0.0;
        for (int j = 0; j < nq; ++j) {
            double g = gap(k[j], lo[j], hi[j]);
            a += g * g;
        }
        double d = std::sqrt(a) * wq;
        for (int o : heaviest) {
            if (d > limit) break;
            int j = nq + 3 * o;
            double gx = gap(k[j], lo[j], hi[j]), gy = gap(k[j + 1], lo[j + 1], hi[j + 1]);
            double gt = heading_gap(k[j + 2], lo[j + 2], hi[j + 2]) * scale;
            d += w[o] * std::sqrt(gx * gx + gy * gy + gt * gt);
        }
        return d;
    }

    struct Query {
        const double* q;
        const double* p;
        std::vector<double> key;
        double best = INFINITY;
        int64_t index = -1;
    };

    // Prune only what is certainly farther: the bound's rounding is allowed for (1e-12 relative,
    // far above the few ulps it can be off), so the best state is never pruned.
    static bool prunes(double b, const Query& s) { return b * (1.0 - 1e-12) > s.best; }

    void search(int32_t c, double b, Query& s) {
        if (prunes(b, s)) return;
        const Cell& cell = cells[c];
        if (cell.dim < 0) {
            const Leaf& leaf = leaves[cell.child];
            const double* x = leaf.data.data();
            for (int32_t i : leaf.items) {
                ++visited;
                double d = distance_to(x, s.q, s.p, s.best);
                x += dim;
                if (d < s.best || (d == s.best && i < s.index)) { s.best = d; s.index = i; }
            }
            return;
        }
        // The query's side of the split first; the other side's bound after it, when the best
        // distance found is smaller and the bound's sum stops sooner.
        int32_t near = cell.child, far = near + 1;
        if (s.key[cell.dim] > cell.split) std::swap(near, far);
        ++bounded;
        search(near, bound(near, s.key.data(), s.best), s);
        ++bounded;
        search(far, bound(far, s.key.data(), s.best), s);
    }

    int64_t nearest(const double* q, const double* p) {
        visited = bounded = 0;
        if (n == 0) return -1;
        Query s;
        s.q = q;
        s.p = p;
        s.key.assign(q, q + nq);
        s.key.insert(s.key.end(), p, p + 3 * m);
        for (int a = 0; a < m; ++a) s.key[nq + 3 * a + 2] = wrap(s.key[nq + 3 * a + 2]);
        search(0, bound(0, s.key.data(), INFINITY), s);
        return s.index;
    }
};

}  // namespace nn
