#pragma once
// The reverse-mode engine: a Var is a cheap handle to a Node that holds the value, the gradient
// and the closure that pushes the gradient to the node's inputs (flashlight style: each op in
// ops_*.cpp computes its value and captures its gradient rule beside it).
//
// Contract:
// - Leaves are made with Var(value, requires_grad). Gradients of leaves accumulate across
//   backward() calls until zero_grad().
// - backward() on a (1, 1) Var runs every recorded closure once, in reverse topological order,
//   then frees the recorded graph (closures, links, intermediate gradients). Calling it twice on
//   the same graph is an error.
// - Inside a NoGradGuard nothing is recorded: ops return plain values (inference).
// - Gradients are only computed for nodes that (transitively) depend on a requires_grad leaf;
//   a leaf whose value did not take part keeps its gradient untouched.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/gemm.h"
#include "core/tensor.h"

namespace nerp::ag {

template <typename T>
struct Node {
  MatT<T> value;
  MatT<T> grad;  // (0, 0) until a gradient arrives
  bool requires_grad = false;
  bool is_leaf = true;
  bool consumed = false;  // set once backward() has freed this node's closure
  std::vector<std::shared_ptr<Node>> inputs;
  // Reads this->grad and accumulates into inputs' grads (only those with requires_grad).
  std::function<void(Node&)> backward_fn;

  // grad += e, allocating on the first contribution (avoids a zero fill and an extra pass).
  template <typename Expr>
  void accumulate(const Expr& e) {
    if (grad.size() == 0)
      grad.noalias() = e;
    else
      grad.noalias() += e;
  }
  // grad += op(a) op(b), written in place by core/gemm.h (no temporary; beta = 0 on the first
  // contribution, so a fresh grad is never read).
  void accumulate_product(const ConstMatRef<T>& a, Op op_a, const ConstMatRef<T>& b, Op op_b) {
    const bool first = grad.size() == 0;
    if (first)
      grad.resize(op_a == Op::kNone ? a.rows() : a.cols(), op_b == Op::kNone ? b.cols() : b.rows());
    gemm<T>(a, op_a, b, op_b, grad, T(1), first ? T(0) : T(1));
  }
};

template <typename T>
class Var {
 public:
  Var() = default;
  // A leaf. requires_grad leaves are parameters or inputs we differentiate with respect to.
  explicit Var(MatT<T> value, bool requires_grad = false) : n_(std::make_shared<Node<T>>()) {
    n_->value = std::move(value);
    n_->requires_grad = requires_grad;
  }
  explicit Var(std::shared_ptr<Node<T>> n) : n_(std::move(n)) {}

  bool defined() const { return n_ != nullptr; }
  const MatT<T>& value() const { return n_->value; }
  // In-place access for optimisers and loaders; never use on a node inside a recorded graph.
  MatT<T>& mutable_value() { return n_->value; }
  const MatT<T>& grad() const { return n_->grad; }
  MatT<T>& mutable_grad() { return n_->grad; }
  bool has_grad() const { return n_->grad.size() != 0; }
  void zero_grad() { n_->grad.resize(0, 0); }
  bool requires_grad() const { return n_->requires_grad; }
  Index rows() const { return n_->value.rows(); }
  Index cols() const { return n_->value.cols(); }
  T item() const;  // the value of a (1, 1) Var

  // Backpropagates from this (1, 1) Var with seed 1.
  void backward() const;
  // Backpropagates a seed of this Var's shape.
  void backward(const MatT<T>& seed) const;

  Node<T>* node() const { return n_.get(); }
  const std::shared_ptr<Node<T>>& node_ptr() const { return n_; }

 private:
  std::shared_ptr<Node<T>> n_;
};

// Whether ops record closures on this thread.
bool grad_enabled();

// Disables recording for its lifetime (inference, optimiser updates). Nests.
class NoGradGuard {
 public:
  NoGradGuard();
  ~NoGradGuard();
  NoGradGuard(const NoGradGuard&) = delete;
  NoGradGuard& operator=(const NoGradGuard&) = delete;

 private:
  bool previous_;
};

// Builds an op's result. When recording is on and any input requires grad, the result keeps its
// inputs and the gradient closure; otherwise it is a plain constant and `backward_fn` is dropped.
template <typename T, typename F>
Var<T> make_op(MatT<T>&& value, std::vector<Var<T>> inputs, F&& backward_fn) {
  auto n = std::make_shared<Node<T>>();
  n->value = std::move(value);
  bool needs = false;
  if (grad_enabled())
    for (const auto& v : inputs) needs = needs || v.requires_grad();
  if (needs) {
    n->requires_grad = true;
    n->is_leaf = false;
    n->inputs.reserve(inputs.size());
    for (auto& v : inputs) n->inputs.push_back(v.node_ptr());
    n->backward_fn = std::forward<F>(backward_fn);
  }
  return Var<T>(std::move(n));
}

}  // namespace nerp::ag
