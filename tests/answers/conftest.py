# The files here are data (answers that test_lab_wrong_answers.py runs in a lab's namespace), not
# modules: the suite's --doctest-modules must not import them.
collect_ignore_glob = ["lab*/*.py"]
