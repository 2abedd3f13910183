"""The views: what a student or a teacher looks at and moves.

- :mod:`~jerimun.views.figures`, :mod:`~jerimun.views.plot`: the labs' static figures (the arm
  drawn from its link frames, the triangles, the reach maps).
- :mod:`~jerimun.views.interactive`, :mod:`~jerimun.views.motion_views`: figures to move
  (sliders, path players, the manipulability ellipsoid).
- :mod:`~jerimun.views.view3d`: the 3D arm (an anywidget; its script ships in ``static/``,
  no CDN).
- :mod:`~jerimun.views.widgets`, :mod:`~jerimun.views.panel_recording`: the arm panel the
  classroom demo drives, on the simulated arm or the real one.

They import the arm and the link, never the course; matplotlib and ipywidgets are imported by
the module that draws, on first use.
"""
