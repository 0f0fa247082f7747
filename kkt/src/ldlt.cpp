#include "tandem/kkt/ldlt.hpp"

#include <Eigen/Dense>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>

// BLAS (Fortran interface).
extern "C" {
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
            const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
            const double* beta, double* c, const int* ldc);
void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m,
            const int* n, const double* alpha, const double* a, const int* lda, double* b,
            const int* ldb);
}

namespace tandem::kkt {
namespace {

using Index = std::size_t;
using Panel = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

Index at(int i) {
  return static_cast<Index>(i);
}

// Multiply-adds above which a front's products go to BLAS (OpenBLAS: its kernels for the
// machine's vector width, faster than Eigen's SSE2 ones on the two robots' factorizations).
constexpr long kBlocked = 20000;
// Entries of L21 up to which the solve's products are plain loops: below it Eigen's
// matrix-vector kernels cost more in set-up than they save.
constexpr int kShortProduct = 256;

// The lower triangle of a symmetric pattern by columns (0..n-1), in the positions given by
// `position`: rows below the diagonal only.
void lower_by_columns(int n, const std::vector<int>& rows, const std::vector<int>& cols,
                      const std::vector<int>& position, std::vector<int>& start,
                      std::vector<int>& index) {
  start.assign(at(n) + 1, 0);
  for (Index e = 0; e < rows.size(); ++e) {
    const int a = position[at(rows[e])], b = position[at(cols[e])];
    if (a != b) ++start[at(std::min(a, b)) + 1];
  }
  for (int j = 0; j < n; ++j) start[at(j) + 1] += start[at(j)];
  std::vector<int> next(start.begin(), start.end() - 1);
  index.assign(at(start.back()), 0);
  for (Index e = 0; e < rows.size(); ++e) {
    const int a = position[at(rows[e])], b = position[at(cols[e])];
    if (a != b) index[at(next[at(std::min(a, b))]++)] = std::max(a, b);
  }
}

// The elimination tree and the nonzeros of each column of L below the diagonal, from the lower
// pattern by columns (row subtrees, as in Davis' LDL: row k of L is the set of tree paths from
// the nonzeros of row k of A towards k).
void elimination_tree(int n, const std::vector<int>& start, const std::vector<int>& index,
                      std::vector<int>& parent, std::vector<int>& below) {
  // Row k of the lower triangle is column k of the upper: transpose the pattern.
  std::vector<int> ustart(at(n) + 1, 0), uindex(index.size());
  for (int r : index) ++ustart[at(r) + 1];
  for (int j = 0; j < n; ++j) ustart[at(j) + 1] += ustart[at(j)];
  std::vector<int> next(ustart.begin(), ustart.end() - 1);
  for (int j = 0; j < n; ++j)
    for (int p = start[at(j)]; p < start[at(j) + 1]; ++p) uindex[at(next[at(index[at(p)])]++)] = j;
  parent.assign(at(n), -1);
  below.assign(at(n), 0);
  std::vector<int> flag(at(n), -1);
  for (int k = 0; k < n; ++k) {
    flag[at(k)] = k;
    for (int p = ustart[at(k)]; p < ustart[at(k) + 1]; ++p)
      for (int i = uindex[at(p)]; flag[at(i)] != k; i = parent[at(i)]) {
        if (parent[at(i)] == -1) parent[at(i)] = k;
        ++below[at(i)];
        flag[at(i)] = k;
      }
  }
}

// The adjacency of a symmetric pattern, diagonal included; char values: only the pattern is read.
using Graph = Eigen::SparseMatrix<char, Eigen::ColMajor, int>;
using Permutation = Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>;

// Approximate minimum degree (Eigen's AMD, the CSparse code) of a symmetric graph; its
// public AMDOrdering would first form A + A^T of a graph that is symmetric already.
void amd(Graph graph, Permutation& permutation) {
  Eigen::internal::minimum_degree_ordering(graph, permutation);
}

// The graph of entries (rows[e], cols[e]) and their transposes, each edge once.
Graph symmetric_graph(int n, const std::vector<int>& rows, const std::vector<int>& cols) {
  std::vector<int> start(at(n) + 1, 0);
  for (Index e = 0; e < rows.size(); ++e)
    if (rows[e] != cols[e]) {
      ++start[at(rows[e]) + 1];
      ++start[at(cols[e]) + 1];
    }
  for (int j = 0; j < n; ++j) start[at(j) + 1] += start[at(j)] + 1;  // + the diagonal
  std::vector<int> index(at(start.back())), next(start.begin(), start.end() - 1);
  for (int j = 0; j < n; ++j) index[at(next[at(j)]++)] = j;
  for (Index e = 0; e < rows.size(); ++e)
    if (rows[e] != cols[e]) {
      index[at(next[at(cols[e])]++)] = rows[e];
      index[at(next[at(rows[e])]++)] = cols[e];
    }
  // Duplicates (an entry given in both triangles, or twice) dropped while compressing.
  Graph graph(n, n);
  graph.reserve(static_cast<Eigen::Index>(index.size()));
  std::vector<int> seen(at(n), -1);
  int* outer = graph.outerIndexPtr();
  int kept = 0;
  for (int j = 0; j < n; ++j) {
    outer[j] = kept;
    for (int p = start[at(j)]; p < next[at(j)]; ++p)
      if (seen[at(index[at(p)])] != j) {
        seen[at(index[at(p)])] = j;
        graph.data().index(kept) = index[at(p)];
        graph.data().value(kept) = 1;
        ++kept;
      }
  }
  outer[n] = kept;
  graph.data().resize(kept);
  return graph;
}

// Approximate minimum degree of the subgraph of `graph` on `nodes`, appended to `sequence`.
void append_amd(const Graph& graph, const std::vector<int>& nodes, std::vector<int>& local,
                std::vector<int>& sequence) {
  const int m = static_cast<int>(nodes.size());
  for (int k = 0; k < m; ++k) local[at(nodes[at(k)])] = k;
  std::vector<int> rows, cols;
  for (int k = 0; k < m; ++k)
    for (Graph::InnerIterator it(graph, nodes[at(k)]); it; ++it)
      if (local[at(it.row())] >= k) {
        rows.push_back(local[at(it.row())]);
        cols.push_back(k);
      }
  Permutation permutation;
  amd(symmetric_graph(m, rows, cols), permutation);
  for (int k = 0; k < m; ++k) sequence.push_back(nodes[at(permutation.indices()[k])]);
  for (int v : nodes) local[at(v)] = -1;
}

// Nested dissection by level sets (George's, with Liu's separators from a matching): from a
// pseudo-peripheral node, breadth-first levels; between two adjacent levels near the middle,
// the least vertex cover of the edges joining them (König: as many nodes as a maximum matching)
// separates the nodes before from those after; both parts are dissected in turn, the separator
// comes after them, and small parts are ordered by AMD. The OCP's KKT matrices are chains of time
// steps, whose levels are slices across the chain: close to METIS' operations, in a fraction of its
// time (docs/design.md). Nodes of very high degree would join every level: they go last, in no
// part.
std::vector<int> level_set_dissection(const Graph& graph) {
  const int n = static_cast<int>(graph.cols());
  const int dense = std::max(16, static_cast<int>(10.0 * std::sqrt(static_cast<double>(n))));
  std::vector<int> member(at(n), 0), level(at(n), -1), local(at(n), -1), sequence, last;
  sequence.reserve(at(n));
  std::vector<int> nodes;
  for (int v = 0; v < n; ++v)
    if (graph.outerIndexPtr()[v + 1] - graph.outerIndexPtr()[v] > dense)
      last.push_back(v);
    else
      nodes.push_back(v);
  int stamp = 0;
  // Breadth-first levels from `root` among the nodes stamped `stamp`: the nodes by level.
  std::vector<int> queue, level_start;
  const auto levels_from = [&](int root) {
    queue.assign(1, root);
    level_start.assign(1, 0);
    level[at(root)] = stamp;
    for (std::size_t head = 0, end = 1; head < queue.size(); ++head) {
      if (head == end) {
        level_start.push_back(static_cast<int>(head));
        end = queue.size();
      }
      for (Graph::InnerIterator it(graph, queue[head]); it; ++it)
        if (member[at(it.row())] == stamp && level[at(it.row())] != stamp) {
          level[at(it.row())] = stamp;
          queue.push_back(it.row());
        }
    }
    level_start.push_back(static_cast<int>(queue.size()));
  };
  constexpr std::size_t kLeaf = 128;
  std::vector<std::pair<std::vector<int>, bool>> stack;
  stack.emplace_back(std::move(nodes), false);
  while (!stack.empty()) {
    auto [part, separator] = std::move(stack.back());
    stack.pop_back();
    if (separator || part.size() <= kLeaf) {
      if (separator)
        sequence.insert(sequence.end(), part.begin(), part.end());
      else
        append_amd(graph, part, local, sequence);
      continue;
    }
    ++stamp;
    for (int v : part) member[at(v)] = stamp;
    // A pseudo-peripheral root: restart from a least-degree node of the last level while that
    // adds levels.
    int root = part.front();
    levels_from(root);
    if (queue.size() < part.size()) {  // not connected: the component reached, then the rest
      std::vector<int> rest;
      for (int v : part)
        if (level[at(v)] != stamp) rest.push_back(v);
      stack.emplace_back(std::move(rest), false);
      stack.emplace_back(std::vector<int>(queue.begin(), queue.end()), false);
      continue;
    }
    for (int tries = 0; tries < 4; ++tries) {
      const std::size_t depth = level_start.size();
      int next = root, least = n + 1;
      for (int q = level_start[depth - 2]; q < level_start[depth - 1]; ++q) {
        const int v = queue[at(q)];
        const int degree = graph.outerIndexPtr()[v + 1] - graph.outerIndexPtr()[v];
        if (degree < least) {
          least = degree;
          next = v;
        }
      }
      ++stamp;
      for (int v : part) member[at(v)] = stamp;
      levels_from(next);
      if (level_start.size() <= depth) break;
      root = next;
    }
    const int depth = static_cast<int>(level_start.size()) - 1;  // levels
    if (depth < 3) {
      append_amd(graph, part, local, sequence);
      continue;
    }
    // Between two adjacent levels, the least vertex cover of the edges joining them separates
    // the levels before from those after (König: as many as a maximum matching). Of the pairs
    // of levels near the middle, the one of the least cover that leaves both sides a fifth.
    const int total = static_cast<int>(queue.size());
    int middle = 1;
    while (middle < depth - 2 && level_start[at(middle + 1)] < total / 2) ++middle;
    std::vector<int> best_cover;
    int best = -1;
    for (int l = std::max(1, middle - 3); l <= std::min(depth - 3, middle + 3); ++l) {
      if (level_start[at(l)] < total / 5 || total - level_start[at(l) + 2] < total / 5) continue;
      const int lb = level_start[at(l)], mb = level_start[at(l) + 1], rb = level_start[at(l) + 2];
      for (int q = lb; q < rb; ++q) local[at(queue[at(q)])] = q - lb;  // left: < mb - lb
      const int left = mb - lb, size = rb - lb;
      std::vector<int> mate(at(size), -1), seen(at(size), -1);
      // Kuhn's augmenting paths from each left node (the levels are a few dozen nodes).
      for (int u = 0; u < left; ++u) {
        std::function<bool(int)> augment = [&](int x) -> bool {
          for (Graph::InnerIterator it(graph, queue[at(lb + x)]); it; ++it) {
            const int y = local[at(it.row())];
            if (y < left || level[at(it.row())] != stamp || seen[at(y)] == u) continue;
            seen[at(y)] = u;
            if (mate[at(y)] == -1 || augment(mate[at(y)])) {
              mate[at(y)] = x;
              mate[at(x)] = y;
              return true;
            }
          }
          return false;
        };
        augment(u);
      }
      // König: Z = what alternating paths reach from the unmatched left nodes; the cover is
      // the left nodes outside Z and the right ones in it.
      std::vector<char> reached(at(size), 0);
      std::vector<int> frontier;
      for (int u = 0; u < left; ++u)
        if (mate[at(u)] == -1) {
          reached[at(u)] = 1;
          frontier.push_back(u);
        }
      while (!frontier.empty()) {
        const int x = frontier.back();
        frontier.pop_back();
        for (Graph::InnerIterator it(graph, queue[at(lb + x)]); it; ++it) {
          const int y = local[at(it.row())];
          if (y < left || level[at(it.row())] != stamp || reached[at(y)]) continue;
          reached[at(y)] = 1;
          if (mate[at(y)] != -1 && !reached[at(mate[at(y)])]) {
            reached[at(mate[at(y)])] = 1;
            frontier.push_back(mate[at(y)]);
          }
        }
      }
      std::vector<int> cover;
      for (int x = 0; x < size; ++x)
        if ((x < left) != static_cast<bool>(reached[at(x)])) cover.push_back(queue[at(lb + x)]);
      for (int q = lb; q < rb; ++q) local[at(queue[at(q)])] = -1;
      if (best == -1 || cover.size() < best_cover.size()) {
        best = l;
        best_cover.swap(cover);
      }
    }
    if (best == -1) {
      append_amd(graph, part, local, sequence);
      continue;
    }
    // Levels before best and the uncovered of best go first; those after, with the uncovered of
    // best + 1, second.
    for (int v : best_cover) level[at(v)] = -4;
    std::vector<int> a, b, s = best_cover;
    for (int q = 0; q < total; ++q) {
      const int v = queue[at(q)];
      if (level[at(v)] == -4) continue;
      (q < level_start[at(best) + 1] ? a : b).push_back(v);
    }
    for (int v : queue) level[at(v)] = -1;
    // Popped in reverse: a, then b, then the separator after both.
    stack.emplace_back(std::move(s), true);
    stack.emplace_back(std::move(b), false);
    stack.emplace_back(std::move(a), false);
  }
  sequence.insert(sequence.end(), last.begin(), last.end());
  return sequence;
}

// A candidate elimination order: the sequence, with each zero-diagonal row given a neighbour
// (below), its elimination tree and the multiply-adds of a simplicial factorization in it
// (what candidates are compared by).
struct Candidate {
  std::vector<int> sequence;  ///< position -> original index
  std::vector<char> follows;  ///< by original index: merged with the row before it
  std::vector<int> parent, below;
  double operations = 0.0;
};

// Each zero-diagonal row needs a neighbour of nonzero diagonal of its own eliminated before it
// or with it, or it is a zero pivot (two rows sharing one neighbour are a singular pair once it
// is eliminated). In the ordering's order, each takes the first of its neighbours not yet
// taken; where that comes after the row, the row moves to just after it, and the two go to one
// front, where they make a 2x2 pivot. The fill stays as it was (eliminating the row first had
// joined its neighbours already), where ordering matched pairs as one node doubles it.
Candidate candidate(int n, const std::vector<int>& rows, const std::vector<int>& cols,
                    const double* values, const std::vector<char>& zero,
                    const std::vector<int>& sequence) {
  const Index nnz = rows.size();
  std::vector<int> position(at(n));
  for (int k = 0; k < n; ++k) position[at(sequence[at(k)])] = k;
  std::vector<int> nstart(at(n) + 1, 0), neighbours;  // of the zero rows: the others' positions
  for (Index e = 0; e < nnz; ++e) {
    const int r = rows[e], c = cols[e];
    if (values[e] == 0.0) continue;  // a structural entry of zero value joins nothing
    if (zero[at(r)] && !zero[at(c)]) ++nstart[at(r) + 1];
    if (zero[at(c)] && !zero[at(r)]) ++nstart[at(c) + 1];
  }
  for (int i = 0; i < n; ++i) nstart[at(i) + 1] += nstart[at(i)];
  neighbours.resize(at(nstart.back()));
  {
    std::vector<int> next_in(nstart.begin(), nstart.end() - 1);
    for (Index e = 0; e < nnz; ++e) {
      const int r = rows[e], c = cols[e];
      if (values[e] == 0.0) continue;
      if (zero[at(r)] && !zero[at(c)]) neighbours[at(next_in[at(r)]++)] = position[at(c)];
      if (zero[at(c)] && !zero[at(r)]) neighbours[at(next_in[at(c)]++)] = position[at(r)];
    }
  }
  Candidate result;
  std::vector<int> guest(at(n), -1);  ///< by position: the zero row that moves after it
  std::vector<char> taken(at(n), 0);  ///< by position
  result.follows.assign(at(n), 0);
  for (int k = 0; k < n; ++k) {
    const int i = sequence[at(k)];
    if (!zero[at(i)]) continue;
    const auto begin = neighbours.begin() + nstart[at(i)],
               end = neighbours.begin() + nstart[at(i) + 1];
    std::sort(begin, end);
    const auto free = std::find_if(begin, end, [&](int p) { return !taken[at(p)]; });
    if (free == end) continue;
    taken[at(*free)] = 1;
    if (*free > k) {
      guest[at(*free)] = i;
      result.follows[at(i)] = 1;
    }
  }
  result.sequence.reserve(at(n));
  for (int k = 0; k < n; ++k) {
    const int i = sequence[at(k)];
    if (result.follows[at(i)]) continue;
    result.sequence.push_back(i);
    if (guest[at(k)] != -1) result.sequence.push_back(guest[at(k)]);
  }
  for (int k = 0; k < n; ++k) position[at(result.sequence[at(k)])] = k;
  std::vector<int> lstart, lindex;
  lower_by_columns(n, rows, cols, position, lstart, lindex);
  elimination_tree(n, lstart, lindex, result.parent, result.below);
  for (int c : result.below) result.operations += static_cast<double>(c) * c;
  return result;
}

// Relaxed amalgamation (CHOLMOD's rule, tighter): merge a front into its parent while the merged
// front stays small or its explicit zeros few; fewer, larger fronts run faster on dense kernels.
// CHOLMOD's own limits (4 columns always, 16 at 80 % zeros) factorized the OCP's matrices more
// slowly than these (docs/design.md).
bool worth_merging(int columns, double zero_fraction) {
  return columns <= 2 || (columns <= 16 && zero_fraction < 0.5) ||
         (columns <= 48 && zero_fraction < 0.1) || zero_fraction < 0.05;
}

}  // namespace

void SparseLdlt::analyse(int n, const std::vector<int>& rows, const std::vector<int>& cols) {
  if (n < 0 || rows.size() != cols.size())
    throw std::invalid_argument("SparseLdlt::analyse: a negative size or rows and cols differ");
  for (Index e = 0; e < rows.size(); ++e)
    if (rows[e] < 0 || rows[e] >= n || cols[e] < 0 || cols[e] >= n)
      throw std::invalid_argument("SparseLdlt::analyse: entry " + std::to_string(e) +
                                  " outside the matrix");
  n_ = n;
  rows_ = rows;
  cols_ = cols;
  values_.assign(rows.size(), 0.0);
  ordered_ = false;
  first_.clear();
  lx_.clear();
  x_.assign(at(n), 0.0);
  r_.assign(at(n), 0.0);
  rhs_.assign(at(n), 0.0);
  original_.assign(at(n), 0.0);
  residual_.assign(at(n), 0.0);
}

void SparseLdlt::order(const double* values) {
  const int n = n_;
  const Index nnz = rows_.size();
  ordered_ = true;
  order_.clear();
  first_.assign(1, 0);
  if (n == 0) return;
  // The rows of (nearly) zero diagonal: a KKT matrix's constraint rows.
  std::vector<double> row_max(at(n), 0.0), diagonal(at(n), 0.0);
  for (Index e = 0; e < nnz; ++e) {
    const double a = std::abs(values[e]);
    row_max[at(rows_[e])] = std::max(row_max[at(rows_[e])], a);
    row_max[at(cols_[e])] = std::max(row_max[at(cols_[e])], a);
    if (rows_[e] == cols_[e]) diagonal[at(rows_[e])] += values[e];
  }
  std::vector<char> zero(at(n));
  for (int i = 0; i < n; ++i)
    zero[at(i)] = !(std::abs(diagonal[at(i)]) > pivot_tolerance * std::max(1.0, row_max[at(i)]));

  // Approximate minimum degree and, where that leaves a factorization of more than ~10^6
  // operations, nested dissection by level sets; the one of fewer operations. On the two
  // robots' KKT matrices dissection takes far fewer operations than AMD; for one robot AMD is
  // as good.
  const Graph graph = symmetric_graph(n, rows_, cols_);
  Candidate chosen;
  if (ordering == Ordering::kNestedDissection) {
    chosen = candidate(n, rows_, cols_, values, zero, level_set_dissection(graph));
  } else {
    Permutation permutation;
    amd(graph, permutation);
    chosen =
        candidate(n, rows_, cols_, values, zero,
                  std::vector<int>(permutation.indices().data(), permutation.indices().data() + n));
    if (ordering == Ordering::kFewerOperations && chosen.operations >= 1e6) {
      Candidate dissected = candidate(n, rows_, cols_, values, zero, level_set_dissection(graph));
      if (dissected.operations < chosen.operations) chosen = std::move(dissected);
    }
  }
  const std::vector<char>& follows = chosen.follows;

  // Postorder the elimination tree (children in ascending order, so that a row and the one it
  // follows, a child and its parent at consecutive positions, stay consecutive). A postorder is
  // a topological order of the tree: the tree and the column counts are the same, relabelled.
  std::vector<int> head(at(n), -1), next(at(n), -1), post;
  post.reserve(at(n));
  for (int j = n - 1; j >= 0; --j)
    if (chosen.parent[at(j)] != -1) {
      next[at(j)] = head[at(chosen.parent[at(j)])];
      head[at(chosen.parent[at(j)])] = j;
    }
  std::vector<int> dfs;
  for (int root = 0; root < n; ++root) {
    if (chosen.parent[at(root)] != -1) continue;
    dfs.push_back(root);
    while (!dfs.empty()) {
      const int j = dfs.back();
      if (head[at(j)] == -1) {
        post.push_back(j);
        dfs.pop_back();
      } else {
        const int child = head[at(j)];
        head[at(j)] = next[at(child)];
        dfs.push_back(child);
      }
    }
  }
  std::vector<int> position(at(n)), renumbered(at(n));
  order_.resize(at(n));
  for (int k = 0; k < n; ++k) {
    order_[at(k)] = chosen.sequence[at(post[at(k)])];
    renumbered[at(post[at(k)])] = k;
  }
  for (int k = 0; k < n; ++k) position[at(order_[at(k)])] = k;
  std::vector<int> parent(at(n)), below(at(n)), lstart, lindex;
  for (int k = 0; k < n; ++k) {
    const int p = chosen.parent[at(post[at(k)])];
    parent[at(k)] = p == -1 ? -1 : renumbered[at(p)];
    below[at(k)] = chosen.below[at(post[at(k)])];
  }
  lower_by_columns(n, rows_, cols_, position, lstart, lindex);

  // Fronts: fundamental supernodes (a column whose parent is the next and has its structure),
  // each moved row kept with the one it follows, then relaxed amalgamation along the chains.
  std::vector<int> fundamental{0};
  for (int k = 1; k < n; ++k)
    if (!(parent[at(k) - 1] == k &&
          (below[at(k) - 1] == below[at(k)] + 1 || follows[at(order_[at(k)])])))
      fundamental.push_back(k);
  fundamental.push_back(n);
  long true_entries = 0;
  for (Index f = 0; f + 1 < fundamental.size(); ++f) {
    const int begin = first_.back(), end = fundamental[f + 1];
    for (int k = fundamental[f]; k < end; ++k) true_entries += below[at(k)];
    const bool last = f + 2 == fundamental.size();
    if (!last && parent[at(end) - 1] == end) {
      const int next_end = fundamental[f + 2];
      long merged_true = true_entries;
      for (int k = end; k < next_end; ++k) merged_true += below[at(k)];
      const long columns = next_end - begin, rows_below = below[at(next_end) - 1];
      const long stored = columns * (columns - 1) / 2 + columns * rows_below;
      const double zeros = 1.0 - static_cast<double>(merged_true) / static_cast<double>(stored);
      if (worth_merging(static_cast<int>(columns), zeros)) continue;
    }
    first_.push_back(end);
    true_entries = 0;
  }
  const int fronts = static_cast<int>(first_.size()) - 1;

  // Each front's rows below its columns: those of A's columns and of its children's fronts.
  std::vector<int> front_of(at(n)), front_parent(at(std::max(fronts, 0)), -1);
  for (int s = 0; s < fronts; ++s)
    for (int k = first_[at(s)]; k < first_[at(s) + 1]; ++k) front_of[at(k)] = s;
  children_.assign(at(std::max(fronts, 0)), 0);
  std::vector<int> child_head(at(std::max(fronts, 0)), -1), child_next(at(std::max(fronts, 0)));
  for (int s = fronts - 1; s >= 0; --s) {
    const int p = parent[at(first_[at(s) + 1]) - 1];
    if (p == -1) continue;
    front_parent[at(s)] = front_of[at(p)];
    ++children_[at(front_parent[at(s)])];
    child_next[at(s)] = child_head[at(front_parent[at(s)])];
    child_head[at(front_parent[at(s)])] = s;
  }
  row_start_.assign(at(fronts) + 1, 0);
  below_rows_.clear();
  std::vector<int> mark(at(n), -1);
  for (int s = 0; s < fronts; ++s) {
    const int end = first_[at(s) + 1];
    const auto begin = below_rows_.size();
    const auto add = [&](int i) {
      if (i >= end && mark[at(i)] != s) {
        mark[at(i)] = s;
        below_rows_.push_back(i);
      }
    };
    for (int k = first_[at(s)]; k < end; ++k)
      for (int p = lstart[at(k)]; p < lstart[at(k) + 1]; ++p) add(lindex[at(p)]);
    for (int c = child_head[at(s)]; c != -1; c = child_next[at(c)])
      for (int p = row_start_[at(c)]; p < row_start_[at(c) + 1]; ++p) add(below_rows_[at(p)]);
    std::sort(below_rows_.begin() + static_cast<long>(begin), below_rows_.end());
    row_start_[at(s) + 1] = static_cast<int>(below_rows_.size());
  }

  // Where every entry of A, and every row of a child's Schur complement, goes in its front.
  panel_.assign(at(fronts) + 1, 0);
  below_ = 0;
  int widest = 0, tallest = 0;
  for (int s = 0; s < fronts; ++s) {
    const long columns = first_[at(s) + 1] - first_[at(s)],
               rows = row_start_[at(s) + 1] - row_start_[at(s)];
    panel_[at(s) + 1] = panel_[at(s)] + (columns + rows) * columns;
    below_ += columns * (columns - 1) / 2 + columns * rows;
    widest = std::max(widest, static_cast<int>(columns));
    tallest = std::max(tallest, static_cast<int>(rows));
  }
  relative_.assign(below_rows_.size(), 0);
  target_.assign(nnz, 0);
  // The entries by the front of their column (the lesser position).
  std::vector<int> bucket_start(at(fronts) + 1, 0), bucket(nnz);
  for (Index e = 0; e < nnz; ++e)
    ++bucket_start[at(front_of[at(std::min(position[at(rows_[e])], position[at(cols_[e])]))]) + 1];
  for (int s = 0; s < fronts; ++s) bucket_start[at(s) + 1] += bucket_start[at(s)];
  {
    std::vector<int> next_in(bucket_start.begin(), bucket_start.end() - 1);
    for (Index e = 0; e < nnz; ++e)
      bucket[at(
          next_in[at(front_of[at(std::min(position[at(rows_[e])], position[at(cols_[e])]))])]++)] =
          static_cast<int>(e);
  }
  std::vector<int> local(at(n), -1);
  for (int s = 0; s < fronts; ++s) {
    const int begin = first_[at(s)], columns = first_[at(s) + 1] - begin;
    for (int k = begin; k < begin + columns; ++k) local[at(k)] = k - begin;
    for (int p = row_start_[at(s)]; p < row_start_[at(s) + 1]; ++p)
      local[at(below_rows_[at(p)])] = columns + p - row_start_[at(s)];
    for (int c = child_head[at(s)]; c != -1; c = child_next[at(c)])
      for (int p = row_start_[at(c)]; p < row_start_[at(c) + 1]; ++p)
        relative_[at(p)] = local[at(below_rows_[at(p)])];
    const long height = columns + row_start_[at(s) + 1] - row_start_[at(s)];
    for (int q = bucket_start[at(s)]; q < bucket_start[at(s) + 1]; ++q) {
      const auto e = at(bucket[at(q)]);
      const int a = position[at(rows_[e])], b = position[at(cols_[e])];
      const int j = std::min(a, b), i = std::max(a, b);
      target_[e] = panel_[at(s)] + (j - begin) * height + local[at(i)];
    }
  }
  // The Schur complements' stack at its deepest.
  long top = 0, deepest = 0;
  std::vector<long> blocks;
  for (int s = 0; s < fronts; ++s) {
    const long rows = row_start_[at(s) + 1] - row_start_[at(s)];
    deepest = std::max(deepest, top + rows * rows);
    for (int c = 0; c < children_[at(s)]; ++c) {
      top -= blocks.back();
      blocks.pop_back();
    }
    if (rows > 0) {
      blocks.push_back(rows * rows);
      top += rows * rows;
    }
  }
  stack_.assign(static_cast<Index>(deepest), 0.0);
  stack_fronts_.assign(at(fronts), 0);
  lx_.assign(static_cast<Index>(panel_.back()), 0.0);
  d_.assign(at(n), 0.0);
  e_.assign(at(n), 0.0);
  pivot_.assign(at(n), 0);
  tolerance_.assign(at(n), 0.0);
  work_.assign(at(widest) * at(std::max(tallest, 2)), 0.0);
  gather_.assign(at(widest + tallest), 0.0);
}

Inertia SparseLdlt::factor(const double* values) {
  if (!ordered_) order(values);
  Inertia inertia;
  const Index nnz = rows_.size();
  std::fill(lx_.begin(), lx_.end(), 0.0);
  // The entries to their fronts, and the pivots' scale: each row's largest entry.
  std::fill(tolerance_.begin(), tolerance_.end(), 0.0);
  for (Index e = 0; e < nnz; ++e) {
    const double v = values[e], a = std::abs(v);
    values_[e] = v;
    lx_[static_cast<Index>(target_[e])] += v;
    tolerance_[at(rows_[e])] = std::max(tolerance_[at(rows_[e])], a);
    tolerance_[at(cols_[e])] = std::max(tolerance_[at(cols_[e])], a);
  }
  for (double& t : tolerance_) t = pivot_tolerance * std::max(1.0, t);
  long top = 0;
  int waiting = 0;
  const int fronts = static_cast<int>(first_.size()) - 1;
  for (int s = 0; s < fronts; ++s) {
    const int begin = first_[at(s)], columns = first_[at(s) + 1] - begin;
    const int rows = row_start_[at(s) + 1] - row_start_[at(s)];
    const Index height = at(columns + rows);
    const long block = static_cast<long>(rows) * rows;
    double* panel = lx_.data() + panel_[at(s)];
    // The children's Schur complements are the top of the stack (the fronts are in postorder);
    // this front's goes above them while they are added, then down in their place.
    const int first_child = waiting - children_[at(s)];
    long base = top;
    for (int w = first_child; w < waiting; ++w) {
      const int c = stack_fronts_[at(w)], m = row_start_[at(c) + 1] - row_start_[at(c)];
      base -= static_cast<long>(m) * m;
    }
    double* update = stack_.data() + top;
    std::fill(update, update + block, 0.0);
    const double* child = stack_.data() + base;
    for (int w = first_child; w < waiting; ++w) {
      const int c = stack_fronts_[at(w)], start = row_start_[at(c)];
      const int m = row_start_[at(c) + 1] - start;
      for (int j = 0; j < m; ++j) {
        const int rj = relative_[at(start + j)];
        for (int i = j; i < m; ++i) {
          const int ri = relative_[at(start + i)];
          const double v = child[at(j) * at(m) + at(i)];
          if (rj < columns)
            panel[at(rj) * height + at(ri)] += v;
          else
            update[at(rj - columns) * at(rows) + at(ri - columns)] += v;
        }
      }
      child += static_cast<long>(m) * m;
    }
    waiting = first_child;
    if (base != top) std::copy(update, update + block, stack_.data() + base);
    update = stack_.data() + base;
    top = base;
    for (int k = 0; k < columns; ++k) pivot_[at(begin + k)] = k;
    factor_front(s, inertia);
    if (rows > 0) {
      // U -= L21 D L21^T, with W = L21 D left in work_ by factor_front.
      const auto stride = Eigen::OuterStride<>(static_cast<long>(height));
      Panel l21(panel + columns, rows, columns, stride);
      Panel w(work_.data(), rows, columns, Eigen::OuterStride<>(rows));
      Panel u(update, rows, rows, Eigen::OuterStride<>(rows));
      if (static_cast<long>(rows) * rows * columns > kBlocked) {
        // The lower triangle by blocks of columns: BLAS has no triangular product of two
        // general matrices, and the blocks above the diagonal are all it computes in excess.
        const int step = 64, ld = static_cast<int>(height);
        const double minus = -1.0, one = 1.0;
        for (int j = 0; j < rows; j += step) {
          const int width = std::min(step, rows - j), height_below = rows - j;
          dgemm_("N", "T", &height_below, &width, &columns, &minus, panel + columns + j, &ld,
                 work_.data() + j, &rows, &one, update + static_cast<long>(j) * rows + j, &rows);
        }
      } else {  // below the size where the blocked kernel's set-up pays
        // Four columns of L21 a pass: a quarter of the passes over U's column.
        for (int j = 0; j < rows; ++j) {
          double* uj = update + static_cast<long>(j) * rows;
          int c = 0;
          for (; c + 4 <= columns; c += 4) {
            const double x0 = w(j, c), x1 = w(j, c + 1), x2 = w(j, c + 2), x3 = w(j, c + 3);
            const double *l0 = &l21(0, c), *l1 = &l21(0, c + 1), *l2 = &l21(0, c + 2),
                         *l3 = &l21(0, c + 3);
            for (int i = j; i < rows; ++i)
              uj[i] -= l0[i] * x0 + l1[i] * x1 + l2[i] * x2 + l3[i] * x3;
          }
          for (; c < columns; ++c) {
            const double x = w(j, c);
            const double* l = &l21(0, c);
            for (int i = j; i < rows; ++i) uj[i] -= l[i] * x;
          }
        }
      }
      stack_fronts_[at(waiting++)] = s;
      top += block;
    }
  }
  perturbed_ = inertia.perturbed;
  return inertia;
}

void SparseLdlt::factor_front(int s, Inertia& inertia) {
  const int begin = first_[at(s)], columns = first_[at(s) + 1] - begin;
  const int rows = row_start_[at(s) + 1] - row_start_[at(s)];
  const Index height = at(columns + rows);
  double* panel = lx_.data() + panel_[at(s)];
  const auto a = [&](int i, int j) -> double& { return panel[at(j) * height + at(i)]; };
  const auto tolerance = [&](int k) {
    return tolerance_[at(order_[at(begin + pivot_[at(begin + k)])])];
  };
  // Symmetric interchange of p < q in the lower triangle (the factorized columns' rows too,
  // and the rows below the front's columns).
  const auto swap = [&](int p, int q) {
    for (int j = 0; j < p; ++j) std::swap(a(p, j), a(q, j));
    std::swap(a(p, p), a(q, q));
    for (int i = p + 1; i < q; ++i) std::swap(a(i, p), a(q, i));
    for (int i = q + 1; i < static_cast<int>(height); ++i) std::swap(a(i, p), a(i, q));
    std::swap(pivot_[at(begin + p)], pivot_[at(begin + q)]);
  };
  const double alpha = (1.0 + std::sqrt(17.0)) / 8.0;
  int k = 0;
  while (k < columns) {
    const double akk = std::abs(a(k, k));
    int r = -1;
    double lambda = 0.0;
    for (int i = k + 1; i < columns; ++i)
      if (std::abs(a(i, k)) > lambda) {
        lambda = std::abs(a(i, k));
        r = i;
      }
    bool two = false;
    if (lambda > tolerance(k) && akk < alpha * lambda) {
      double sigma = 0.0;
      for (int j = k; j < r; ++j) sigma = std::max(sigma, std::abs(a(r, j)));
      for (int i = r + 1; i < columns; ++i) sigma = std::max(sigma, std::abs(a(i, r)));
      if (akk * sigma >= alpha * lambda * lambda) {
        // 1x1 on k
      } else if (std::abs(a(r, r)) >= alpha * sigma) {
        swap(k, r);
      } else {
        if (r != k + 1) swap(k + 1, r);
        two = true;
      }
    }
    if (!two) {
      double d = a(k, k);
      const double t = tolerance(k);
      if (!(std::abs(d) > t)) {
        d = d > 0.0 ? t : -t;
        ++inertia.perturbed;
      }
      a(k, k) = d;
      const double inverse = 1.0 / d;
      for (int j = k + 1; j < columns; ++j) {
        const double f = a(j, k) * inverse;
        for (int i = j; i < columns; ++i) a(i, j) -= f * a(i, k);
      }
      for (int i = k + 1; i < columns; ++i) a(i, k) *= inverse;
      d_[at(begin + k)] = d;
      e_[at(begin + k)] = 0.0;
      ++(d > 0.0 ? inertia.positive : inertia.negative);
      k += 1;
    } else {
      const double p = a(k, k), b = a(k + 1, k), c = a(k + 1, k + 1), det = p * c - b * b;
      for (int j = k + 2; j < columns; ++j) {
        const double x = a(j, k), y = a(j, k + 1);
        const double f = (c * x - b * y) / det, g = (p * y - b * x) / det;
        for (int i = j; i < columns; ++i) a(i, j) -= f * a(i, k) + g * a(i, k + 1);
      }
      for (int i = k + 2; i < columns; ++i) {
        const double x = a(i, k), y = a(i, k + 1);
        a(i, k) = (c * x - b * y) / det;
        a(i, k + 1) = (p * y - b * x) / det;
      }
      a(k + 1, k) = 0.0;
      d_[at(begin + k)] = p;
      d_[at(begin + k + 1)] = c;
      e_[at(begin + k)] = b;
      e_[at(begin + k + 1)] = 0.0;
      if (det < 0.0) {
        ++inertia.positive;
        ++inertia.negative;
      } else {
        inertia.positive += p > 0.0 ? 2 : 0;
        inertia.negative += p > 0.0 ? 0 : 2;
      }
      k += 2;
    }
  }
  if (rows == 0) return;
  // The rows below: W = F21 L11^-T (this front's part of the Schur complement needs it), then
  // L21 = W D^-1.
  Panel l11(panel, columns, columns, Eigen::OuterStride<>(static_cast<long>(height)));
  Panel l21(panel + columns, rows, columns, Eigen::OuterStride<>(static_cast<long>(height)));
  if (static_cast<long>(rows) * columns * columns > kBlocked) {
    const int ld = static_cast<int>(height);
    const double one = 1.0;
    dtrsm_("R", "L", "T", "U", &rows, &columns, &one, panel, &ld, panel + columns, &ld);
  } else {
    for (int j = 0; j < columns; ++j)
      for (int c = j + 1; c < columns; ++c) {
        const double x = l11(c, j);
        if (x != 0.0)
          for (int i = 0; i < rows; ++i) l21(i, c) -= l21(i, j) * x;
      }
  }
  Panel w(work_.data(), rows, columns, Eigen::OuterStride<>(rows));
  w = l21;
  for (int j = 0; j < columns; ++j) {
    const double e = e_[at(begin + j)];
    if (e == 0.0) {
      l21.col(j) *= 1.0 / d_[at(begin + j)];
      continue;
    }
    const double p = d_[at(begin + j)], c = d_[at(begin + j + 1)], det = p * c - e * e;
    for (int i = 0; i < rows; ++i) {
      const double x = w(i, j), y = w(i, j + 1);
      l21(i, j) = (c * x - e * y) / det;
      l21(i, j + 1) = (p * y - e * x) / det;
    }
    ++j;
  }
}

void SparseLdlt::solve_ordered(std::vector<double>& x) const {
  const int fronts = static_cast<int>(first_.size()) - 1;
  double* g = gather_.data();
  for (int s = 0; s < fronts; ++s) {
    const int begin = first_[at(s)], columns = first_[at(s) + 1] - begin;
    const int start = row_start_[at(s)], rows = row_start_[at(s) + 1] - start;
    const long height = columns + rows;
    const double* panel = lx_.data() + panel_[at(s)];
    for (int i = 0; i < columns; ++i) g[i] = x[at(begin + pivot_[at(begin + i)])];
    for (int j = 0; j < columns; ++j)
      for (int i = j + 1; i < columns; ++i)
        g[i] -= panel[at(j) * at(static_cast<int>(height)) + at(i)] * g[j];
    if (rows > 0) {  // x(below) -= L21 g
      double* t = g + columns;
      if (rows * columns > kShortProduct) {
        Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> l21(
            panel + columns, rows, columns, Eigen::OuterStride<>(height));
        Eigen::Map<Eigen::VectorXd>(t, rows).noalias() =
            l21 * Eigen::Map<const Eigen::VectorXd>(g, columns);
      } else {
        std::fill(t, t + rows, 0.0);
        for (int j = 0; j < columns; ++j) {
          const double* l = panel + at(j) * at(static_cast<int>(height)) + columns;
          const double gj = g[j];
          for (int i = 0; i < rows; ++i) t[i] += l[i] * gj;
        }
      }
      for (int i = 0; i < rows; ++i) x[at(below_rows_[at(start + i)])] -= t[i];
    }
    for (int j = 0; j < columns; ++j) {
      const double e = e_[at(begin + j)];
      if (e == 0.0) {
        g[j] /= d_[at(begin + j)];
        continue;
      }
      const double p = d_[at(begin + j)], c = d_[at(begin + j + 1)], det = p * c - e * e;
      const double u = g[j], v = g[j + 1];
      g[j] = (c * u - e * v) / det;
      g[j + 1] = (p * v - e * u) / det;
      ++j;
    }
    for (int i = 0; i < columns; ++i) x[at(begin + pivot_[at(begin + i)])] = g[i];
  }
  for (int s = fronts - 1; s >= 0; --s) {
    const int begin = first_[at(s)], columns = first_[at(s) + 1] - begin;
    const int start = row_start_[at(s)], rows = row_start_[at(s) + 1] - start;
    const long height = columns + rows;
    const double* panel = lx_.data() + panel_[at(s)];
    for (int i = 0; i < columns; ++i) g[i] = x[at(begin + pivot_[at(begin + i)])];
    if (rows > 0) {  // g -= L21^T x(below)
      double* t = g + columns;
      for (int i = 0; i < rows; ++i) t[i] = x[at(below_rows_[at(start + i)])];
      if (rows * columns > kShortProduct) {
        Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> l21(
            panel + columns, rows, columns, Eigen::OuterStride<>(height));
        Eigen::Map<Eigen::VectorXd>(g, columns).noalias() -=
            l21.transpose() * Eigen::Map<const Eigen::VectorXd>(t, rows);
      } else {
        for (int j = 0; j < columns; ++j) {
          const double* l = panel + at(j) * at(static_cast<int>(height)) + columns;
          double sum = 0.0;
          for (int i = 0; i < rows; ++i) sum += l[i] * t[i];
          g[j] -= sum;
        }
      }
    }
    for (int j = columns - 1; j >= 0; --j)
      for (int i = j + 1; i < columns; ++i)
        g[j] -= panel[at(j) * at(static_cast<int>(height)) + at(i)] * g[i];
    for (int i = 0; i < columns; ++i) x[at(begin + pivot_[at(begin + i)])] = g[i];
  }
}

void SparseLdlt::solve(double* b) const {
  if (!ordered_) throw std::logic_error("SparseLdlt::solve before factor");
  for (int k = 0; k < n_; ++k) rhs_[at(k)] = b[order_[at(k)]];
  x_ = rhs_;
  solve_ordered(x_);
  // After static pivoting the factors are of a nearby matrix: refine on the matrix itself.
  for (int step = 0; perturbed_ > 0 && step < refinement_steps; ++step) {
    for (int k = 0; k < n_; ++k) original_[at(order_[at(k)])] = x_[at(k)];
    std::copy(b, b + n_, residual_.begin());
    for (Index e = 0; e < rows_.size(); ++e) {
      const auto i = at(rows_[e]), j = at(cols_[e]);
      residual_[i] -= values_[e] * original_[j];
      if (i != j) residual_[j] -= values_[e] * original_[i];
    }
    for (int k = 0; k < n_; ++k) r_[at(k)] = residual_[at(order_[at(k)])];
    solve_ordered(r_);
    for (int k = 0; k < n_; ++k) x_[at(k)] += r_[at(k)];
  }
  for (int k = 0; k < n_; ++k) b[order_[at(k)]] = x_[at(k)];
}

}  // namespace tandem::kkt
