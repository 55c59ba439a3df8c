"""The domain model: the robot and its geometry (anchors, pulleys, poses, orientations,
the wrench matrix of Eq. 1-2), directions and queries (Eq. 3-7), tasks, designs, lost cables."""
