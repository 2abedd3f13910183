"""The course: the labs as an instructor writes, releases, translates and grades them.

- :mod:`~jerimun.course.release`, :mod:`~jerimun.course.hints`,
  :mod:`~jerimun.course.student_repo`: solution notebooks -> student labs, their hints, a
  student's own repository.
- :mod:`~jerimun.course.i18n`: the labs in another language (catalogues of notebooks, the
  extraction of the kit's student-facing messages, translated feedback).
- :mod:`~jerimun.course.grading`: the autograder, a pipeline (see its package docstring).
- :mod:`~jerimun.course.lab7`: lab 7's hardware session.

It imports the arm and the link, never the views.
"""
