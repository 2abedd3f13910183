"""The grading pipeline's steps, one module each, in the order
:func:`~jerimun.course.grading.batch.grade` calls them; each has one entry:

1. :mod:`~jerimun.course.grading.steps.discover`: :func:`find_work`, what is to be graded;
2. :mod:`~jerimun.course.grading.steps.read`: :func:`read_all`, each submission's answers;
3. :mod:`~jerimun.course.grading.steps.splice`: :func:`splice_all`, the answers scanned and put
   into the instructor's notebook;
4. :mod:`~jerimun.course.grading.steps.run`: :func:`run_all`, the notebooks run (sandbox,
   checker), here or on dask;
5. :mod:`~jerimun.course.grading.steps.interpret`: :func:`interpret_all`, records to rows;
6. :mod:`~jerimun.course.grading.steps.write`: :func:`write_all`, the rows to the files.

Each step hands the next a plain object (``Work``, ``Reading``, ``Spliced``, ``Ran``, rows);
the options are one :class:`~jerimun.course.grading.settings.Settings`. This package imports
none of them (a step is imported by its module's name).
"""
