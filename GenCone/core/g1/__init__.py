"""The G1 toolkit of the branched cones' junctions (thesis VIII-XI), pure numpy: Bernstein
polynomials and tensor-product Bezier patches (:mod:`.bezier`), the G1 conditions between two
patches as linear maps of their control points (:mod:`.conditions`), chapter X's elevation
matrices for uniform B-splines (:mod:`.elevation`), the thesis' triangular Gregory-Bezier patch
(:mod:`.gregory`) and the connection functions' constraints at a vertex of N patches
(:mod:`.vertex`)."""
