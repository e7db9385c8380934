#include "tools/eval/person_out.hpp"

#include <algorithm>
#include <stdexcept>

#include "engine/method/alignment.hpp"
#include "engine/method/found_groups.hpp"
#include "engine/method/marker_groups.hpp"
#include "engine/method/segmentation.hpp"

namespace kata::cli {

std::vector<double> aligned_truth(const Recording& take, const Recording& actor, const TrainingParams& params) {
  const FramePairs pairs =
      align_dtw(group_series(take, groups_of_takes({&take}, params.user_groups, "user " + take.source.path),
                             params.alignment_window),
                group_series(actor, resolve_guessed_groups(actor.layout(), "actor " + actor.source.path),
                             params.alignment_window),
                params.dtw);
  std::vector<double> truth(take.frame_count(), -1.0);
  for (std::size_t i = 0; i < pairs.size(); ++i) truth[pairs.user_frame[i]] = static_cast<double>(pairs.actor_frame[i]);
  return truth;
}

std::vector<PersonOut> leave_one_person_out(const std::vector<TrainingMotion>& motions,
                                            const std::vector<std::vector<std::string>>& persons,
                                            const TrainingParams& params) {
  std::vector<PersonOut> out;
  for (std::size_t m = 0; m < motions.size(); ++m) {
    const TrainingMotion& motion = motions[m];
    std::vector<std::string> people = persons[m];
    std::sort(people.begin(), people.end());
    people.erase(std::unique(people.begin(), people.end()), people.end());
    if (people.size() < 2) continue;
    for (const std::string& person : people) {
      PersonOut row;
      row.motion = motion.name;
      row.person = person;
      TrainingMotion without{motion.name, motion.actor, {}};
      std::vector<const Recording*> held_out;
      for (std::size_t u = 0; u < motion.users.size(); ++u) {
        if (persons[m][u] == person) {
          held_out.push_back(&motion.users[u]);
        } else {
          without.users.push_back(motion.users[u]);
        }
      }
      row.takes = held_out.size();
      row.other_takes = without.users.size();
      TrainingResult trained;
      try {
        trained = train({without}, params);
        row.trained = true;
      } catch (const std::exception& e) {
        row.refusal = e.what();
      }
      if (row.trained) {
        std::vector<EvalPlay> plays;
        for (const Recording* take : held_out) {
          EvalPlay play;
          play.name = take->source.path;
          play.recording = prepare_play(trained.tables, *take, play.name);
          play.motion = 0;
          play.truth = aligned_truth(*take, motion.actor, params);
          plays.push_back(std::move(play));
        }
        EvalParams eval;
        eval.reset_each_play = true;
        const EvalReport report = evaluate(trained.tables, plays, eval);
        row.score = *report.selected(eval).frame_error;
      }
      out.push_back(std::move(row));
    }
  }
  return out;
}

}  // namespace kata::cli
