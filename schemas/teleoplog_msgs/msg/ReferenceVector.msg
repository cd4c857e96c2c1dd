# A named vector of values: the whole-body reference of the paper (Appendix II), or any
# other per-tick vector whose channels have names (errors, achieved references...).
# header.stamp: the time the values refer to (see docs/log-format.md, per topic).
std_msgs/Header header
string[] names
float64[] values
