#!/usr/bin/env bash
# Run the ROS-free core's tests with the numpy and shapely of Ubuntu 24.04 (Noble), the
# libraries a normal ROS 2 Jazzy install resolves python3-numpy and python3-shapely to
# (rosdep: numpy 1.26.4, shapely 2.0.3 with GEOS 3.11), so that code needing newer ones
# (shapely.orient_polygons is 2.1; 301cf46 used it) fails here and not on a robot.
#
# The venv is build/ubuntu-libraries-venv (inside the repository, like .venv); PuLP, highspy,
# PyYAML, pytest and hypothesis are requirements.txt's.  One test is left out, for a reason
# of the libraries, not of the package: it compares a grid spacing of targets 3e-160 m apart
# with GEOS's distance, which GEOS 3.11 underflows (1.8e-160 for 3e-160).  (Two that compare
# visibility with shapely's covers() had been left out too, until 486ccca: GEOS 3.11's
# covers() accepts some segments with an end a rounding error inside an obstacle, in one
# direction only, and the package now tests the ends itself as the references do.)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
PYTHON=${PYTHON:-python3.11}
VENV=build/ubuntu-libraries-venv
pin() { grep -i "^$1==" requirements.txt | head -1 | sed 's/;.*//'; }
if [ ! -x "$VENV/bin/python" ]; then
    "$PYTHON" -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --disable-pip-version-check numpy==1.26.4 shapely==2.0.3 \
    "$(pin PuLP)" "$(pin highspy)" "$(pin PyYAML)" "$(pin pytest)" "$(pin pytest-timeout)" \
    "$(pin hypothesis)"
"$VENV/bin/python" -c 'import numpy, shapely; print("[ubuntu-libraries] numpy", numpy.__version__, "shapely", shapely.__version__, "GEOS", shapely.geos_version_string)'
CORE_TESTS=(
    test/test_workspace.py test/test_visibility.py test/test_models.py test/test_coverage.py
    test/test_instance.py test/test_triangulation.py test/test_review_geometry.py
    test/test_review_instance_geometry.py test/test_review_coverage.py test/test_exact.py
    test/test_greedy.py test/test_constant_factor.py test/test_deployment.py
    test/test_core_review_deployment.py test/test_placement_solve.py test/test_swap_search.py
    test/test_half_cuts.py test/test_review_algorithms.py test/test_review_exact_fuzz.py
    test/test_approximation_bounds.py test/test_files.py test/test_review_search_internals.py
    test/test_exactness_review_rounds.py test/test_exactness_review_user_models.py
    test/test_mip_backends.py test/test_readme_example.py test/test_review_checker.py
    test/test_review_deployment_files.py test/test_review_heuristics.py
    test/test_review_localize.py test/test_review_paper_conformance.py
    test/test_review_geometry_core.py
)
PYTHONPATH="$PWD" "$VENV/bin/python" -m pytest -q -p no:cacheprovider \
    -W ignore::DeprecationWarning "${CORE_TESTS[@]}" \
    --deselect "test/test_review_coverage.py::test_targets_closer_than_geos_can_square_get_a_grid_at_their_scale[3e-160]"
