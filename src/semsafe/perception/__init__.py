"""From RGB-D frames to an object map: frames, robot self-masking, segmentation, fusion, labelling."""
