"""The autograder's parts (``jerimun grade`` and :mod:`jerimun.grade` are the entry points).

- :mod:`jerimun.grading.course`: the instructor's solution notebooks, their answer and check cells.
- :mod:`jerimun.grading.submissions`: finding, reading and splicing the students' notebooks.
- :mod:`jerimun.grading.scan`: a static look at answer code for reaches into the grader or kernel.
- :mod:`jerimun.grading.kernel_guard`: runs inside the grading kernel; restores trusted state
  before every instructor cell and certifies that a check cell ran to its end.
- :mod:`jerimun.grading.nbval_plugin`: a pytest plugin beside nbval; records each cell's result
  under the course's stable cell id and notices a kernel that died.
- :mod:`jerimun.grading.runner`: runs a batch of spliced notebooks with pytest + nbval.
"""
