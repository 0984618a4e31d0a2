#include "bamddpg/learning/return_window.h"

#include <stdexcept>
#include <string>

namespace bamddpg {

ReturnWindow::ReturnWindow(int steps, double gamma, int state_size, int action_size) : steps_(steps), gamma_(gamma) {
  if (steps < 1) throw std::invalid_argument("n_step " + std::to_string(steps) + " is below 1");
  if (!(gamma >= 0.0 && gamma <= 1.0))
    throw std::invalid_argument("gamma " + std::to_string(gamma) + " is outside [0, 1]");
  states_ = Matrix::Zero(state_size, steps);
  actions_ = Matrix::Zero(action_size, steps);
  rewards_.assign(static_cast<size_t>(steps), 0.0);
}

void ReturnWindow::clear() {
  oldest_ = 0;
  pending_ = 0;
}

void ReturnWindow::add(const Scalar* state, const Scalar* action, double reward) {
  if (full()) throw std::logic_error("return window: add() to a full window");
  const int slot = (oldest_ + pending_) % steps_;
  states_.col(slot) = Eigen::Map<const Vector>(state, states_.rows());
  actions_.col(slot) = Eigen::Map<const Vector>(action, actions_.rows());
  rewards_[static_cast<size_t>(slot)] = reward;
  ++pending_;
}

TransitionView ReturnWindow::takeOldest(const Scalar* next_state, bool terminal) {
  if (pending_ == 0) throw std::logic_error("return window: takeOldest() from an empty window");
  // Summed in double from the oldest reward on: one step gives r_t itself, as a one-step target has it.
  double sum = 0.0, discount = 1.0;
  for (int k = 0; k < pending_; ++k) {
    sum += discount * rewards_[static_cast<size_t>((oldest_ + k) % steps_)];
    discount *= gamma_;
  }
  const TransitionView view{states_.col(oldest_).data(),
                            actions_.col(oldest_).data(),
                            static_cast<Scalar>(sum),
                            next_state,
                            terminal,
                            pending_};
  oldest_ = (oldest_ + 1) % steps_;
  --pending_;
  return view;
}

}  // namespace bamddpg
