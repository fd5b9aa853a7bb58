//! Perception: lidar points clustered into pedestrians' virtual boxes, tracked over time.
