# The book's pages in order. Lessons are found by the glob: every notebooks/NN-slug/NN-slug.ipynb,
# in lesson order, with no list to keep up to date.
format: jb-book
root: intro
parts:
  - caption: Using the course
    chapters:
      - file: student-guide
      - file: teacher-guide
      - file: term-without-jupyterhub
      - file: authors-guide
  - caption: Lessons
    numbered: false
    chapters:
      - glob: lessons/*/*
