# flight: the onboard runtime (issues 5 and 6). It must never link Ipopt, NLopt
# or OpenCV; nothing is built here yet.
