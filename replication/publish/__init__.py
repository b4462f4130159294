"""What a reader gets: figures, the output folder, the chapter reports and the book's glue."""
