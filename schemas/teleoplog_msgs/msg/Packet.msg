# One operator datagram as the robot received it (forward channel, Appendix III).
# header.stamp = receive_time (robot clock). tau_f = receive_time - send_time (S8).
std_msgs/Header header
uint32 seq
int64 send_time_ns
int64 receive_time_ns
string[] names
float64[] values
