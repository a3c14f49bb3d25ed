# recorder: topics -> one rosbag2 bag (rosbags) per run, under output_dir.
/**/recorder:
  ros__parameters:
    output_dir: bags
    storage: mcap                    # mcap or sqlite3
    experiment: run                  # part of the bag name: <YYYYmmdd-HHMMSS>_<experiment>
    discovery_period_s: 0.5
    # topics: the joint's topics by default (see vsa_ros/params.py JOINT_TOPICS)
