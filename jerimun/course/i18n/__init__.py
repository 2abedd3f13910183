"""The course in another language: the tools around the message catalogue.

The catalogue itself and :func:`~jerimun.i18n.translate` are :mod:`jerimun.i18n`, at the root
beside the errors, because every part's messages are translated. Here:

- :mod:`~jerimun.course.i18n.notebooks`: a lab notebook's cells in another language;
- :mod:`~jerimun.course.i18n.extract`: every student-facing string of the kit, for translators;
- :mod:`~jerimun.course.i18n.feedback`: a student's feedback file in their language.
"""
