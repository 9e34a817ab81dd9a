"""cogarch's own ROS message package, ``cogarch_msgs``: what no standard message carries.

ROS has no standard message for speech with a speaker and an addressee, nor for a people
sensor's detections with a mood reading. The simulator served over DDS needs both to give a
mission the same senses it has in one process (docs/ros2.md): who answered (the elevator
actions ask someone else when one person refuses), whom the robot spoke to, and what the
simulated people sensor saw. They are ``.msg`` definitions, registered in the rosbags type
store (:func:`cogarch.ros.messages.typestore`) like ROS's own, so the DDS types, the CDR and
the bag schemas come from them the same way. A ROS 2 peer that wants them builds a package
``cogarch_msgs`` from these texts (``ros2 pkg create`` + ``rosidl_generate_interfaces``).

The plain ``say`` / ``heard`` std_msgs/String topics stay what a real robot's text-to-speech
and speech recogniser use; these travel beside them.
"""

from __future__ import annotations

#: type name -> .msg text. Dependencies before the types that use them.
DEFINITIONS: dict[str, str] = {
    "cogarch_msgs/msg/Utterance": """\
# One utterance: the robot speaking (to someone, or aimed at a point) or a person heard.
builtin_interfaces/Time stamp
string speaker     # who spoke: a person's name, "" when unknown
string to          # whom it is meant for: a name the robot heard them as, "" for anyone near
bool aimed         # the voice is aimed at 'at' (the person standing there is meant)
geometry_msgs/Point at   # in the map frame
string text
""",
    "cogarch_msgs/msg/PersonObservation": """\
# One person seen by a people sensor in one frame (cogarch.observations.PersonObservation).
geometry_msgs/Point position   # the torso point, in the array's header frame
float64 confidence             # detector score in [0, 1]
string mood                    # the mood read from a visible face, "" when none was seen
float64[] mood_probabilities   # per mood in cogarch.observations.MOODS order; empty: none
bool facing_robot              # the face was visible
string name                    # who it is, when a recogniser knows ("" otherwise)
""",
    "cogarch_msgs/msg/PersonObservationArray": """\
# The people a sensor saw in one frame.
std_msgs/Header header
cogarch_msgs/PersonObservation[] people
""",
}


def register(store: object) -> None:
    """Add the cogarch_msgs types to a rosbags type store."""
    from rosbags.typesys import get_types_from_msg

    types: dict = {}
    for name, text in DEFINITIONS.items():
        types.update(get_types_from_msg(text, name))
    store.register(types)  # type: ignore[attr-defined]


__all__ = ["DEFINITIONS", "register"]
