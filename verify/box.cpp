// Boxes, leaf verdicts and partition trees of the certifier (certify.hpp). Compiled with
// -frounding-math.
#include <slvs/model/enum_names.hpp>
#include <slvs/verify/certify.hpp>

#include <algorithm>
#include <stdexcept>

namespace slvs::inline verify {

Box::Box(Eigen::VectorXd l, Eigen::VectorXd h) : lo(std::move(l)), hi(std::move(h)) {
  if (lo.size() != hi.size()) throw std::invalid_argument("Box: bounds of different sizes");
  for (int i = 0; i < lo.size(); ++i)
    if (!(lo(i) <= hi(i))) throw std::invalid_argument("Box: lower bound above upper bound");
}

Eigen::VectorXd Box::mid() const {
  Eigen::VectorXd m(lo.size());
  for (int i = 0; i < lo.size(); ++i) m(i) = Interval(lo(i), hi(i)).mid();
  return m;
}

bool Box::contains(const Box& inner) const {
  for (int i = 0; i < lo.size(); ++i)
    if (!(lo(i) <= inner.lo(i) && inner.hi(i) <= hi(i))) return false;
  return true;
}

bool Box::contains(const Eigen::VectorXd& z) const {
  for (int i = 0; i < lo.size(); ++i)
    if (!(lo(i) <= z(i) && z(i) <= hi(i))) return false;
  return true;
}

IntervalVector Box::intervals() const {
  return intervals(0, dim());
}

IntervalVector Box::intervals(int first, int count) const {
  IntervalVector v(count);
  for (int i = 0; i < count; ++i) v(i) = Interval(lo(first + i), hi(first + i));
  return v;
}

Box Box::concat(const Box& a, const Box& b) {
  Eigen::VectorXd l(a.dim() + b.dim()), h(a.dim() + b.dim());
  l << a.lo, b.lo;
  h << a.hi, b.hi;
  return Box(l, h);
}

Box Box::head(int n) const {
  return Box(lo.head(n), hi.head(n));
}
Box Box::tail(int m) const {
  return Box(lo.tail(m), hi.tail(m));
}

std::vector<PartitionTree::Leaf> PartitionTree::leaves() const {
  std::vector<Leaf> out;
  std::size_t index = 0;
  std::vector<Box> stack{root};
  while (!stack.empty()) {
    if (index >= preorder.size()) throw std::invalid_argument("partition tree: truncated");
    const Box box = stack.back();
    stack.pop_back();
    const Node& node = preorder[index++];
    if (node.split_dim < 0) {
      out.push_back({box, node.verdict});
      continue;
    }
    const int d = node.split_dim;
    if (d >= box.dim() || !(box.lo(d) < node.split_value && node.split_value < box.hi(d)))
      throw std::invalid_argument("partition tree: split value outside its box");
    Box lower = box, upper = box;
    lower.hi(d) = node.split_value;
    upper.lo(d) = node.split_value;
    stack.push_back(upper);
    stack.push_back(lower);
  }
  if (index != preorder.size()) throw std::invalid_argument("partition tree: overlong");
  return out;
}

long PartitionTree::count(BoxVerdict v) const {
  long n = 0;
  for (const Node& node : preorder)
    if (node.split_dim < 0 && node.verdict == v) ++n;
  return n;
}

}  // namespace slvs::inline verify
