// backward(): reverse topological order from the root, then free the graph.
#include <unordered_set>

#include "autograd/variable.h"

namespace nerp::ag {
namespace {
thread_local bool g_grad_enabled = true;
}

bool grad_enabled() {
  return g_grad_enabled;
}
NoGradGuard::NoGradGuard() : previous_(g_grad_enabled) {
  g_grad_enabled = false;
}
NoGradGuard::~NoGradGuard() {
  g_grad_enabled = previous_;
}

template <typename T>
T Var<T>::item() const {
  NERP_CHECK_SHAPE(rows() == 1 && cols() == 1,
                   "item(): expected a (1, 1) value, got " + shape_str(value()));
  return value()(0, 0);
}

template <typename T>
void Var<T>::backward() const {
  NERP_CHECK_SHAPE(rows() == 1 && cols() == 1, "backward(): expected a scalar (1, 1) root, got " +
                                                   shape_str(value()) +
                                                   "; pass a seed of that shape instead");
  backward(MatT<T>::Ones(1, 1));
}

template <typename T>
void Var<T>::backward(const MatT<T>& seed) const {
  NERP_CHECK_SHAPE(
      seed.rows() == rows() && seed.cols() == cols(),
      "backward(): seed " + shape_str(seed) + " does not match value " + shape_str(value()));
  NERP_CHECK(!n_->consumed, "backward(): this graph was already backpropagated and freed");
  if (!n_->requires_grad) return;  // nothing depends on a parameter

  // Iterative post-order DFS: deep graphs must not overflow the stack.
  // Owning pointers: freeing a node's links below must not destroy nodes still to be visited.
  std::vector<std::shared_ptr<Node<T>>> order;
  std::unordered_set<Node<T>*> seen;
  std::vector<std::pair<std::shared_ptr<Node<T>>, std::size_t>> stack{{n_, 0}};
  seen.insert(n_.get());
  while (!stack.empty()) {
    auto& [node, next] = stack.back();
    if (next < node->inputs.size()) {
      const std::shared_ptr<Node<T>>& in = node->inputs[next++];
      if (in->requires_grad && !in->is_leaf && seen.insert(in.get()).second)
        stack.push_back({in, 0});
    } else {
      order.push_back(std::move(node));
      stack.pop_back();
    }
  }

  n_->accumulate(seed);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    Node<T>* node = it->get();
    if (node->is_leaf) continue;  // a requires_grad leaf as root: its gradient is the seed
    if (node->grad.size() != 0 && node->backward_fn) node->backward_fn(*node);
    // Free as we go: once a node has pushed its gradient, its closure, links and gradient are
    // dead weight (this is what keeps peak memory at one forward pass plus one gradient).
    node->backward_fn = nullptr;
    node->inputs.clear();
    node->grad.resize(0, 0);
    node->consumed = true;
    it->reset();
  }
}

template class Var<float>;
template class Var<double>;

}  // namespace nerp::ag
