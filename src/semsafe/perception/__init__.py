"""From RGB-D frames to an object map: frames, rendering, segmentation, fusion, labelling."""
