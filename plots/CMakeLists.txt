# plots: figures over OpenCV (issue 7). Nothing is built here yet.
