"""vsa-ctl's pure side: trajectory CSV files, the watch table, the status summary. No ROS."""
