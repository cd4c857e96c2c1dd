# Robot-side status at one tick (simulated or kinematic robot).
std_msgs/Header header
bool fallen
float64 left_contact_force    # N, normal force under the left foot
float64 right_contact_force   # N
string[] relaxed_constraints  # IK constraints that needed a slack this tick
