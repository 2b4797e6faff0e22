"""One case end to end: the case (:mod:`~samen_viz.study.case`, light to import, so that the
command line checks input before it loads the planners), planning its three paths
(:mod:`~samen_viz.study.plan`) and tracking them (:mod:`~samen_viz.study.track`)."""
