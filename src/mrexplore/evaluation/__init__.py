"""The evaluator: every metric defined once (:mod:`mrexplore.evaluation.record`) and computed by
pure functions of maps, truth and trace (:mod:`mrexplore.evaluation.metrics`)."""
