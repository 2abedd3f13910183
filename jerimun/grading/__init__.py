"""The autograder, in one package (``jerimun grade`` is its command; :mod:`jerimun.grade` keeps
the old import path of its entry points).

The run, in order:

- :mod:`jerimun.grading.batch`: :func:`~jerimun.grading.batch.grade`, one class's batch from
  the submissions folder to the written files.
- :mod:`jerimun.grading.course`: the instructor's solution notebooks, their answer and check cells.
- :mod:`jerimun.grading.submissions`: finding, reading and splicing the students' notebooks.
- :mod:`jerimun.grading.scan`: a static look at answer code for reaches into the grader or kernel;
  :mod:`jerimun.grading.allow`: the allow-list of what of the kit each answer may use.
- :mod:`jerimun.grading.outside`: the splice for the verdict given outside the kernel (what the
  kernel runs, what the checker runs, which checks a flag costs).
- :mod:`jerimun.grading.checker`: the trusted checker process that runs the check cells and
  gives the verdict, with the student's names bound to proxies;
  :mod:`jerimun.grading.checker_client` starts it beside each kernel;
  :mod:`jerimun.grading.answer_server` serves its calls in the kernel;
  :mod:`jerimun.grading.wire` is the channel between them (plain data only).
- :mod:`jerimun.grading.runner`: runs a batch of spliced notebooks with pytest + nbval.
- :mod:`jerimun.grading.nbval_plugin`: a pytest plugin beside nbval; records each cell's result
  under the course's stable cell id and notices a kernel that died.
- :mod:`jerimun.grading.sandbox`: each kernel in a bubblewrap sandbox, with limits.
- :mod:`jerimun.grading.kernel_guard`: the previous grader's (``--verdict kernel``): runs inside
  the grading kernel, restores trusted state before every instructor cell and certifies that a
  check cell ran to its end.
- :mod:`jerimun.grading.distributed`: the same runs on dask.distributed workers.
- :mod:`jerimun.grading.journal`, :mod:`jerimun.grading.progress`: results kept as they arrive
  (``--resume``), and a progress bar or log lines.
- :mod:`jerimun.grading.results`: records to rows, and rows to grades.csv, totals.csv, feedback.

- :mod:`jerimun.grading.checks`: the check helpers a lab's check cells call (``check``,
  ``Cases``, ``expect_close``, ...), in Jupyter and in the grading kernel alike. Released labs
  import them by their public path, ``from jerimun.checking import ...`` (a re-export).
"""
