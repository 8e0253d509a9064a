"""Scannable answer sheets: the layout as data (:mod:`.layout`, pure) and its PDF (:mod:`.pdf`).

``layout_copy(paper_id, title, copy)`` gives a copy's :class:`~.layout.SheetLayout` (its page
count is what ``ExamCopy.sheet_pages`` records); ``draw_sheet(canvas, layout)`` draws it onto a
reportlab canvas (one ``showPage`` per sheet page), ``sheet_pdf``/``sheets_pdf`` make PDFs.
The scanner (:mod:`quizgen.scan`) reads the same layout objects.
"""
