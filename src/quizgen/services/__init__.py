"""Service functions shared by the REST API and the web pages: one implementation per rule.

Each module takes the repository, the caller and the settings and returns plain records; the
API routes map them to schemas and the web pages to templates.
"""
