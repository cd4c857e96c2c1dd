# The prescient predictor's state at one 100 Hz tick (Appendix IV).
# header.stamp = the tick time (robot clock).
std_msgs/Header header
string mode            # idle | delayed | recognising | prescient | fallback
string task            # recognised task, empty until recognised
string[] task_names
float64[] task_distances  # S17 distance of each task
float64 alpha          # time modulation (S18), NaN until estimated
float64 tau_f          # measured forward delay of the latest packet, s (S8); NaN before any
float64 tau_b          # backward delay the robot anticipates, s (S9)
string[] names
float64[] beta         # blending weight per channel (S28)
