// keeps the metrics library non-empty until its first source lands; delete then
