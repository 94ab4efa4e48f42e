#include "train/train_loop.h"

#include <algorithm>

#include "core/error.h"
#include "core/interrupt.h"

namespace nerp::train {

TrainingLoop::TrainingLoop(LoopPosition& position, std::int64_t total_steps, bool show_progress)
    : p_(position),
      bar_("train", total_steps),
      was_quiet_(ProgressBar::quiet()),
      quiet_changed_(!show_progress),
      start_(Clock::now()) {
  if (quiet_changed_) ProgressBar::set_quiet(true);
  bar_.tick(p_.step);
}

TrainingLoop::~TrainingLoop() {
  finish();
}

void TrainingLoop::finish() {
  if (finished_) return;
  finished_ = true;
  bar_.finish();
  if (quiet_changed_) ProgressBar::set_quiet(was_quiet_);
}

double TrainingLoop::train_seconds() const {
  return p_.train_seconds + std::chrono::duration<double>(Clock::now() - start_).count();
}

bool TrainingLoop::run(const LoopCadence& c, std::size_t n, const LoopSteps& steps) {
  NERP_CHECK(n >= 1, "training loop: no items");
  auto window_start = Clock::now();
  std::int64_t window_items = 0;
  while (p_.epoch < c.epochs) {
    steps.begin_epoch(p_.epoch);
    while (p_.pos < n) {
      const std::size_t used = steps.train_step();
      p_.pos += used;
      p_.step += 1;
      p_.sum_count += 1;
      window_items += static_cast<std::int64_t>(used);
      bar_.tick();

      const bool epoch_end = p_.pos >= n;
      const bool do_val = p_.step % c.val_every == 0 || epoch_end;
      if (do_val) steps.validate();
      if (p_.step % c.log_every == 0 || do_val) {
        const double secs = std::chrono::duration<double>(Clock::now() - window_start).count();
        steps.write_row(do_val, static_cast<double>(window_items) / std::max(secs, 1e-9));
        p_.sum_count = 0;
        window_items = 0;
        window_start = Clock::now();
      }
      if (epoch_end) {
        p_.epoch += 1;
        p_.pos = 0;
      }
      if (p_.step % c.checkpoint_every == 0 || epoch_end) steps.checkpoint();
      if (steps.stop ? steps.stop() : interrupted()) {
        steps.checkpoint();
        return true;
      }
      if (epoch_end) break;
    }
  }
  return false;
}

}  // namespace nerp::train
